package org.tomodem.core;

/**
 * Fits the container's cylinder, bottom plane and hole to the beads that touch them
 * ({@code tomodem fit-container}, eq. 3 of Tsukahara et al. 2008); with an image, also to the
 * bright wall. Writes the container JSON of the contract.
 *
 * <pre>
 *   ContainerFit.fit("beads.csv", "container.json", "", Double.NaN, null);
 * </pre>
 */
public final class ContainerFit {
    private ContainerFit() {}

    /**
     * @param image the tomograph for the wall estimate, "" for none
     * @param holeRadiusUm the hole radius to write instead of the fitted one, NaN to fit it
     */
    public static ArgList args(String beads, String outJson, String image, double holeRadiusUm, String residuals) {
        return ArgList.of("fit-container").input("beads", beads).out(outJson).inputIfSet("--image", image)
                .nonNegativeIfSet("--hole-radius-um", holeRadiusUm).outputIfSet("--residuals", residuals);
    }

    public static void fit(String beads, String outJson, String image, double holeRadiusUm, ProgressListener p) {
        args(beads, outJson, image, holeRadiusUm, "").run(p);
    }
}
