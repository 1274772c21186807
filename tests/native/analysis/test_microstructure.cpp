#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "tomodem/error.hpp"
#include "tomodem/microstructure.hpp"

using namespace tomodem;

namespace {
Container upright(double R) {
    Container c;
    c.axis_point_um = {0, 0, 0};
    c.axis_dir = {0, 0, 1};
    c.radius_um = R;
    c.bottom_point_um = {0, 0, 0};
    c.bottom_normal = {0, 0, 1};
    return c;
}
Bead bead(std::int64_t id, double x, double y, double z, double r) {
    Bead b;
    b.id = id;
    b.centre_um = {x, y, z};
    b.radius_um = r;
    return b;
}
}  // namespace

TEST(Microstructure, SlabVolumesOfASphereSumToItsVolume) {
    EXPECT_NEAR(sphere_slab_volume(0, 2, -5, 5), 4.0 / 3 * M_PI * 8, 1e-12);
    EXPECT_NEAR(sphere_slab_volume(0, 2, 0, 5), 2.0 / 3 * M_PI * 8, 1e-12);
    EXPECT_EQ(sphere_slab_volume(0, 2, 3, 5), 0.0);
}

TEST(Microstructure, DiskInDiskAreaMatchesTheLimits) {
    EXPECT_NEAR(disk_in_disk_area(0, 1, 2), M_PI, 1e-12);         // inside
    EXPECT_NEAR(disk_in_disk_area(5, 1, 2), 0.0, 1e-12);          // outside
    // A lens against a fine grid count of the same region.
    const double h = 1e-3;
    double count = 0;
    for (double x = 1; x < 3; x += h)
        for (double y = -1; y < 1; y += h) {
            const double X = x + h / 2, Y = y + h / 2;
            count += ((X - 2) * (X - 2) + Y * Y < 1) && (X * X + Y * Y < 4);
        }
    EXPECT_NEAR(disk_in_disk_area(2, 1, 2), count * h * h, 2e-3);
    // Continuity at the tangency from inside.
    EXPECT_NEAR(disk_in_disk_area(1 - 1e-9, 1, 2), M_PI, 1e-6);
}

TEST(Microstructure, ProfilesIntegrateToTheBeadVolumeExactly) {
    const Container c = upright(3000);
    BeadList beads = {bead(1, 1200, -800, 1000, 275), bead(2, 0, 0, 1000, 250), bead(3, -2700, 0, 1000, 290)};
    MicrostructureOptions o;
    o.core_from_um = 0;
    o.core_to_um = 2000;
    const auto m = analyse_microstructure(beads, c, o);
    double vb = 0;
    for (const auto& b : beads) vb += 4.0 / 3 * M_PI * std::pow(b.radius_um, 3);
    const double bin = m.axial.position_um[1] - m.axial.position_um[0];
    double va = 0;
    for (double phi : m.axial.packing_fraction) va += phi * M_PI * 3000.0 * 3000 * bin;
    EXPECT_NEAR(va / vb, 1.0, 1e-12);
    const double wbin = m.wall.position_um[1] - m.wall.position_um[0];
    double vw = 0;
    for (std::size_t b = 0; b < m.wall.position_um.size(); ++b) {
        const double ro = 3000 - b * wbin, ri = std::max(0.0, 3000 - (b + 1) * wbin);
        vw += m.wall.packing_fraction[b] * M_PI * (ro * ro - ri * ri) * 2000;
    }
    EXPECT_NEAR(vw / vb, 1.0, 1e-6);
    EXPECT_NEAR(m.core_packing_fraction, vb / (M_PI * 3000.0 * 3000 * 2000), 1e-12);
    // The bead touching the wall (gap 10 um > 2% of 271.7) is not in contact; the others neither.
    EXPECT_TRUE(m.contacts.empty());
}

TEST(Microstructure, CubicLatticeHasCoordinationSixInsideAndPiOverSixFilling) {
    // Touching spheres of radius 100 on a cubic lattice of spacing 200,
    // centred in a wide container: interior beads have exactly 6 contacts.
    const Container c = upright(5000);
    BeadList beads;
    std::int64_t id = 1;
    for (int i = -5; i <= 5; ++i)
        for (int j = -5; j <= 5; ++j)
            for (int k = 0; k < 12; ++k) beads.push_back(bead(id++, i * 200.0, j * 200.0, 100 + k * 200.0, 100));
    MicrostructureOptions o;
    o.core_from_um = 600;
    o.core_to_um = 1800;
    o.axial_bin_um = 200;
    const auto m = analyse_microstructure(beads, c, o);
    EXPECT_NEAR(m.contact_gap_um, 2.0, 1e-12);
    // Bonds of an 11 x 11 x 12 lattice: 3 n^2 m - ... counted directly.
    EXPECT_EQ(m.contacts.size(), static_cast<std::size_t>(10 * 11 * 12 * 2 + 11 * 11 * 11));
    for (std::size_t i = 0; i < beads.size(); ++i) {
        const auto& p = beads[i].centre_um;
        if (std::fabs(p[0]) < 1000 && std::fabs(p[1]) < 1000 && p[2] > 100 && p[2] < 2300) {
            EXPECT_EQ(m.coordination[i], 6);
        }
    }
    // The packing fraction of the lattice's own footprint: pi/6 times the
    // share of the cross-section the 2200 x 2200 um block covers.
    const double share = 2200.0 * 2200 / (M_PI * 5000.0 * 5000);
    for (std::size_t b = 0; b < m.axial.position_um.size(); ++b) {
        const double z = m.axial.position_um[b];
        if (z > 300 && z < 2100) {
            EXPECT_NEAR(m.axial.packing_fraction[b], M_PI / 6 * share, 1e-9) << z;
        }
    }
}

TEST(Microstructure, ContactsRespectTheStatedGap) {
    const Container c = upright(3000);
    MicrostructureOptions o;
    o.contact_gap_um = 1.0;
    BeadList beads = {bead(1, 0, 0, 500, 100), bead(2, 200.9, 0, 500, 100), bead(3, 0, 201.1, 500, 100)};
    const auto m = analyse_microstructure(beads, c, o);
    ASSERT_EQ(m.contacts.size(), 1u);
    EXPECT_EQ(m.contacts[0].id_a, 1);
    EXPECT_EQ(m.contacts[0].id_b, 2);
    EXPECT_NEAR(m.contacts[0].gap_um, 0.9, 1e-9);
}

TEST(Microstructure, RadiusHistogramCountsEveryBeadAndMatchesTheNominalCurve) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(275, 27);
    BeadList beads;
    for (int i = 0; i < 4000; ++i) beads.push_back(bead(i + 1, 0, 0, 1000 + i, g(rng)));
    MicrostructureOptions o;
    o.nominal_mean_um = 275;
    o.nominal_sd_um = 27;
    const auto m = analyse_microstructure(beads, upright(3000), o);
    EXPECT_EQ(std::accumulate(m.radius_counts.begin(), m.radius_counts.end(), 0.0), 4000.0);
    EXPECT_NEAR(m.mean_radius_um, 275, 1.5);
    EXPECT_NEAR(m.sd_radius_um, 27, 1.5);
    EXPECT_NEAR(std::accumulate(m.radius_nominal_counts.begin(), m.radius_nominal_counts.end(), 0.0), 4000.0, 80.0);
}

TEST(Microstructure, EmptyListIsAClearError) {
    EXPECT_THROW(analyse_microstructure({}, upright(3000)), InvalidInput);
}
