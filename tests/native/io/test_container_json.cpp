#include <gtest/gtest.h>

#include <cmath>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

using namespace tomodem;

namespace {
const char* kGood = R"({
  "axis_point_um": [3000, 3000, 0], "axis_dir": [0, 0, 1], "radius_um": 3000,
  "bottom_point_um": [3000, 3000, 1000], "bottom_normal": [0, 0, 1],
  "hole_radius_um": 750, "hole_depth_um": 1000
})";

std::string message_of(const std::string& text) {
    try {
        parse_container_json(text, "c.json");
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(ContainerJson, ReadsTheContractKeysAndDefaultsTheHoleCentre) {
    const Container c = parse_container_json(kGood, "c.json");
    EXPECT_EQ(c.radius_um, 3000);
    EXPECT_EQ(c.hole_radius_um, 750);
    const Vec3 h = c.hole_center();
    EXPECT_DOUBLE_EQ(h[0], 3000);
    EXPECT_DOUBLE_EQ(h[1], 3000);
    EXPECT_DOUBLE_EQ(h[2], 1000);
}

TEST(ContainerJson, HoleCentreOfATiltedAxisLiesOnTheBottomPlane) {
    Container c = parse_container_json(kGood, "c.json");
    const double t = 1.4 * M_PI / 180;
    c.axis_dir = {std::sin(t), 0, std::cos(t)};
    const Vec3 h = c.hole_center();
    EXPECT_NEAR(h[2], 1000, 1e-9);
    EXPECT_NEAR(h[0], 3000 + 1000 * std::tan(t), 1e-9);
}

TEST(ContainerJson, RoundTripKeepsFitDiagnostics) {
    Container c = parse_container_json(kGood, "c.json");
    c.rms_residual_um = 0.25;
    c.n_beads_used = 120;
    c.source = "beads";
    c.stderr_axis_deg = 0.001;
    const Container d = parse_container_json(format_container_json(c), "x");
    EXPECT_EQ(d.rms_residual_um, 0.25);
    EXPECT_EQ(d.n_beads_used, 120);
    EXPECT_EQ(d.source, "beads");
    EXPECT_EQ(d.stderr_axis_deg, 0.001);
    EXPECT_EQ(d.axis_point_um, c.axis_point_um);
}

TEST(ContainerJson, BadInputNamesTheKey) {
    EXPECT_NE(message_of("{").find("c.json line 1: not valid JSON"), std::string::npos);
    EXPECT_NE(message_of("{\"axis_dir\": [0,0,1]}").find("missing key \"axis_point_um\""), std::string::npos);
    std::string s = kGood;
    EXPECT_NE(message_of(std::string(s).replace(s.find("3000,"), 5, "\"a\",")).find("axis_point_um"), std::string::npos);
    EXPECT_NE(message_of(std::string(s).replace(s.find("[0, 0, 1]"), 9, "[0, 0, 2]")).find("unit vector"), std::string::npos);
    EXPECT_NE(message_of(std::string(s).replace(s.find("\"radius_um\": 3000"), 17, "\"radius_um\": -1")).find("radius_um\" must be positive"),
              std::string::npos);
    EXPECT_NE(message_of(std::string(s).replace(s.find("750"), 3, "5000")).find("hole_radius_um"), std::string::npos);
    EXPECT_NE(message_of("[1,2]").find("must be a JSON object"), std::string::npos);
}
