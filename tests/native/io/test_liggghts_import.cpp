// LIGGGHTS custom dumps back to beads: frames, units, columns, and errors that
// name the line.
#include <gtest/gtest.h>

#include <sstream>

#include "tomodem/error.hpp"
#include "tomodem/liggghts.hpp"

using namespace tomodem;

namespace {

const char* kTwoFrames =
    "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-0.01 0.01\n-0.01 0.01\n-0.01 0.01\n"
    "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n"
    "7 1 0.00025 0.001 0.002 0.003 0.1 0 0 0 0 1\n"
    "3 2 0.0003 -0.001 0 0.0005 0 0 -0.2 0 0 0\n"
    "ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n-0.01 0.01\n-0.01 0.01\n-0.01 0.01\n"
    "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n"
    "7 1 0.00025 0.0011 0.002 0.0025 0 0 -0.5 3 0 0\n";

LiggghtsDumpFrame parse(const std::string& text, std::optional<std::int64_t> ts = std::nullopt) {
    std::istringstream in(text);
    return parse_liggghts_dump(in, "d.dump", ts);
}

std::string message_of(const std::string& text, std::optional<std::int64_t> ts = std::nullopt) {
    try {
        parse(text, ts);
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(LiggghtsImport, LastFrameInMicrometresWithIdsKept) {
    const LiggghtsDumpFrame f = parse(kTwoFrames);
    EXPECT_EQ(f.timestep, 1000);
    EXPECT_EQ(f.frames_in_file, 2);
    ASSERT_EQ(f.beads.size(), 1u);
    EXPECT_EQ(f.beads[0].id, 7);
    EXPECT_NEAR(f.beads[0].centre_um[0], 1100.0, 1e-9);
    EXPECT_NEAR(f.beads[0].centre_um[2], 2500.0, 1e-9);
    EXPECT_NEAR(f.beads[0].radius_um, 250.0, 1e-9);
    EXPECT_NEAR(f.beads[0].velocity_um_s[2], -5e5, 1e-6);
    EXPECT_EQ(f.beads[0].angular_velocity_rad_s[0], 3.0);
}

TEST(LiggghtsImport, ChosenTimestepSortedById) {
    const LiggghtsDumpFrame f = parse(kTwoFrames, 0);
    EXPECT_EQ(f.timestep, 0);
    ASSERT_EQ(f.beads.size(), 2u);
    EXPECT_EQ(f.beads[0].id, 3);
    EXPECT_EQ(f.beads[1].id, 7);
    EXPECT_NEAR(f.beads[0].radius_um, 300.0, 1e-9);
    EXPECT_NEAR(f.beads[0].velocity_um_s[2], -2e5, 1e-6);
    const std::string m = message_of(kTwoFrames, 5);
    EXPECT_NE(m.find("no frame at timestep 5 (timesteps present: 0, 1000)"), std::string::npos) << m;
}

TEST(LiggghtsImport, DiameterColumnAndOtherLengthUnits) {
    const std::string text =
        "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS x y z diameter id\n1 2 3 0.5 9\n";
    std::istringstream in(text);
    const LiggghtsDumpFrame f = parse_liggghts_dump(in, "mm.dump", std::nullopt, 1e-3);  // millimetres
    ASSERT_EQ(f.beads.size(), 1u);
    EXPECT_EQ(f.beads[0].id, 9);
    EXPECT_NEAR(f.beads[0].radius_um, 250.0, 1e-9);
    EXPECT_NEAR(f.beads[0].centre_um[1], 2000.0, 1e-9);
    EXPECT_EQ(f.beads[0].velocity_um_s[0], 0.0);
}

TEST(LiggghtsImport, MalformedDumpsNameTheLine) {
    std::string t = kTwoFrames;
    t.replace(t.find("0.0005 0 0 -0.2"), 6, "0.0x05");
    EXPECT_NE(message_of(t).find("d.dump line 11: z '0.0x05' is not a number"), std::string::npos) << message_of(t);

    t = kTwoFrames;
    t.replace(t.find("3 2 0.0003"), 10, "7 2 0.0003");
    EXPECT_NE(message_of(t).find("d.dump line 11: duplicate id 7"), std::string::npos) << message_of(t);

    t = kTwoFrames;
    t.replace(t.find("7 1 0.00025 0.0011"), 18, "7 1 0.00025");
    EXPECT_NE(message_of(t).find("d.dump line 21: expected 12 values, found 11"), std::string::npos) << message_of(t);

    t = std::string(kTwoFrames).substr(0, std::string(kTwoFrames).rfind("7 1"));
    EXPECT_NE(message_of(t).find("ends after line 20 while reading atom 1 of 1 of timestep 1000"), std::string::npos)
        << message_of(t);

    t = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id xs ys zs radius\n1 0.5 0.5 0.5 0.1\n";
    EXPECT_NE(message_of(t).find("line 9: scaled or unwrapped coordinates"), std::string::npos) << message_of(t);

    t = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id x y z\n1 0.5 0.5 0.5\n";
    EXPECT_NE(message_of(t).find("line 9: dump has no column 'radius' or 'diameter'"), std::string::npos);

    t = "ITEM: TIMESTEP\nabc\n";
    EXPECT_NE(message_of(t).find("d.dump line 2: timestep 'abc' is not an integer"), std::string::npos)
        << message_of(t);

    EXPECT_NE(message_of("hello\n").find("d.dump line 1: expected 'ITEM: TIMESTEP'"), std::string::npos);
    EXPECT_NE(message_of("").find("no dump frame"), std::string::npos);

    t = kTwoFrames;
    t.replace(t.find("7 1 0.00025 0.001 "), 11, "7 1 -0.0002");
    EXPECT_NE(message_of(t).find("line 10: radius -0.0002 is not positive"), std::string::npos) << message_of(t);
}

TEST(LiggghtsImport, MissingFileIsAnIoError) {
    EXPECT_THROW(read_liggghts_dump("/nonexistent/x.dump"), IoError);
}

TEST(LiggghtsImport, ProvenanceIsCarriedById) {
    BeadList ref(2);
    ref[0].id = 7;
    ref[0].status = BeadStatus::Flagged;
    ref[0].flag_reason = "border";
    ref[1].id = 8;
    ref[1].status = BeadStatus::Manual;
    LiggghtsDumpFrame f = parse(kTwoFrames, 0);
    EXPECT_EQ(carry_bead_provenance(f.beads, ref), 1);  // id 3 has no reference
    EXPECT_EQ(f.beads[1].status, BeadStatus::Flagged);
    EXPECT_EQ(f.beads[1].flag_reason, "border");
    EXPECT_EQ(f.beads[0].status, BeadStatus::Auto);
}
