#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

using namespace tomodem;

namespace {
std::string message_of(const std::string& text) {
    try {
        parse_beads_csv(text, "b.csv");
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(BeadsCsv, RoundTripKeepsEveryFieldBitForBit) {
    BeadList in(2);
    in[0].id = 7;
    in[0].centre_um = {1.0 / 3.0, 2.5e3, -0.125};
    in[0].radius_um = 275.123456789;
    in[0].status = BeadStatus::Flagged;
    in[0].flag_reason = "under_segmented";
    in[0].quality = 0.5;
    in[0].velocity_um_s = {1, 2, 3};
    in[0].fixed = true;
    in[0].shape = "ellipsoid";
    in[1].id = 8;
    in[1].centre_um = {4, 5, 6};
    in[1].radius_um = 1e-3;
    const BeadList out = parse_beads_csv(format_beads_csv(in), "x");
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].id, 7);
    EXPECT_EQ(out[0].centre_um, in[0].centre_um);
    EXPECT_EQ(out[0].radius_um, in[0].radius_um);
    EXPECT_EQ(out[0].status, BeadStatus::Flagged);
    EXPECT_EQ(out[0].flag_reason, "under_segmented");
    EXPECT_EQ(out[0].quality, 0.5);
    EXPECT_EQ(out[0].velocity_um_s, in[0].velocity_um_s);
    EXPECT_TRUE(out[0].fixed);
    EXPECT_EQ(out[0].shape, "ellipsoid");
    EXPECT_EQ(out[1].status, BeadStatus::Auto);
    EXPECT_FALSE(out[1].fixed);
}

TEST(BeadsCsv, HeaderStartsWithTheContractColumns) {
    BeadList in(1);
    in[0].id = 1;
    in[0].radius_um = 1;
    EXPECT_EQ(format_beads_csv(in).substr(0, 34), "id,x_um,y_um,z_um,r_um,status\n1,0,");
}

TEST(BeadsCsv, StatusMayBeAbsentAndUnknownColumnsAreIgnored) {
    const auto b = parse_beads_csv("r_um,z_um,colour,id,y_um,x_um\r\n2,3,red,5,1,0\r\n", "b.csv");
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].id, 5);
    EXPECT_EQ(b[0].radius_um, 2);
    EXPECT_EQ(b[0].centre_um[2], 3);
    EXPECT_EQ(b[0].status, BeadStatus::Auto);
}

TEST(BeadsCsv, BadInputIsRefusedNamingTheLine) {
    const std::string h = "id,x_um,y_um,z_um,r_um,status\n";
    EXPECT_NE(message_of("id,x_um,y_um,z_um\n1,2,3,4\n").find("missing required column r_um"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,0,0,1,auto\n1,0,0,0,1,auto\n").find("b.csv line 3: duplicate id 1"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,abc,0,1,auto\n").find("b.csv line 2: column y_um = 'abc' is not a number"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,nan,0,1,auto\n").find("not finite"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,inf,0,1,auto\n").find("not finite"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,0,0,-2,auto\n").find("must be positive"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,0,0,0,auto\n").find("must be positive"), std::string::npos);
    EXPECT_NE(message_of(h + "0,0,0,0,1,auto\n").find("id 0 must be positive"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,0,0,1,weird\n").find("unknown bead status 'weird'"), std::string::npos);
    EXPECT_NE(message_of(h + "1,0,0\n").find("b.csv line 2: 3 fields"), std::string::npos);
    EXPECT_NE(message_of("").find("empty file"), std::string::npos);
}

TEST(BeadsCsv, SpreadsheetQuirksAreAccepted) {
    // A BOM, quoted fields, spaces and integral floats as ids.
    const auto b = parse_beads_csv("\xEF\xBB\xBFid,x_um,y_um,z_um,r_um,status\n\"3.0\", 1 ,2,3,4,\"manual\"\n\n", "b.csv");
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].id, 3);
    EXPECT_EQ(b[0].centre_um[0], 1);
    EXPECT_EQ(b[0].status, BeadStatus::Manual);
}

TEST(AtomicFile, FailedWriteLeavesNoFileUnderTheRequestedName) {
    const auto dir = std::filesystem::temp_directory_path() / "tomodem_io_test";
    std::filesystem::create_directories(dir);
    const auto target = (dir / "beads.csv").string();
    std::filesystem::remove(target);
    EXPECT_THROW(write_file_atomic(target, [](std::ostream& o) {
                     o << "id,x_um\n1,";
                     throw IoError("interrupted");
                 }),
                 IoError);
    EXPECT_FALSE(std::filesystem::exists(target));
    for (const auto& e : std::filesystem::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
    BeadList one(1);
    one[0].id = 1;
    one[0].radius_um = 2;
    write_beads_csv(target, one);
    EXPECT_EQ(read_beads_csv(target).size(), 1u);
    std::filesystem::remove_all(dir);
}

TEST(AtomicFile, MissingFolderIsAnIoErrorNamingThePath) {
    try {
        write_file_atomic("/nonexistent_dir_xyz/beads.csv", std::string("x"));
        FAIL();
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_xyz/beads.csv"), std::string::npos);
    }
}
