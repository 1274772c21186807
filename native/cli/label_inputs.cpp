#include "label_inputs.hpp"

#include "tomodem/distance.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/segment.hpp"

namespace tomodem::cli {

LabelVolume read_label_input(const std::string& path, const std::optional<std::array<double, 3>>& voxel_um) {
    LabelVolume L = read_labels_tiff(path);
    if (voxel_um) {
        for (double v : *voxel_um)
            if (!(v > 0)) throw InvalidInput("--voxel-um: voxel sizes must be positive");
        L.set_spacing(Spacing{(*voxel_um)[0], (*voxel_um)[1], (*voxel_um)[2]});
    }
    return L;
}

Volume<float> distance_for_labels(const LabelVolume& L, const std::string& labels_path,
                                  const std::optional<std::string>& distance_path) {
    if (distance_path) {
        Volume<float> d = read_tiff_as<float>(*distance_path);
        if (!(d.dims() == L.dims()))
            throw InvalidInput(*distance_path + ": the distance map's size differs from the labels' (" + labels_path + ")");
        d.set_spacing(L.spacing());
        return d;
    }
    Volume<uint8_t> b(L.dims(), L.spacing());
    for (std::size_t p = 0; p < L.size(); ++p) b.data()[p] = L.data()[p] ? 255 : 0;
    return distance_map(b);
}

}  // namespace tomodem::cli
