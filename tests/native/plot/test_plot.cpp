#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <zlib.h>

#include "tomodem/error.hpp"
#include "tomodem/plot.hpp"

using namespace tomodem;

TEST(Png, EncodesAValidSignatureAndSize) {
    std::vector<std::uint8_t> rgb(4 * 3 * 3, 0);
    const auto png = encode_png_rgb(rgb, 4, 3);
    ASSERT_GT(png.size(), 33u);
    EXPECT_EQ(png[1], 'P');
    EXPECT_EQ(png[12], 'I');  // IHDR first
    EXPECT_EQ(png[19], 4);    // width
    EXPECT_EQ(png[23], 3);    // height
    EXPECT_THROW(encode_png_rgb(rgb, 5, 3), InvalidInput);
}

TEST(Plot, SeriesAreDrawnInTheirColourInsideTheFrame) {
    Plot p("t", "x", "y", 400, 300);
    p.bars({1, 2, 3}, {3, 5, 2}, 0.8, "counts");
    const auto px = p.render();
    // The palette's first colour must appear (the bars), and white background dominates.
    std::size_t blue = 0, white = 0;
    for (std::size_t i = 0; i < px.size(); i += 3) {
        blue += px[i] == 31 && px[i + 1] == 119 && px[i + 2] == 180;
        white += px[i] == 255 && px[i + 1] == 255 && px[i + 2] == 255;
    }
    EXPECT_GT(blue, 2000u);
    EXPECT_GT(white, px.size() / 3 / 2);
}

TEST(Plot, LogAxesSkipNonPositiveValuesInsteadOfFailing) {
    Plot p("eta", "eps", "eta", 400, 300);
    p.log_y();
    p.line({1, 2, 3, 4}, {0, 10, 100, -1}, "eta");
    EXPECT_NO_THROW(p.render());
}

TEST(Plot, MismatchedSeriesIsRefused) {
    Plot p("t", "x", "y");
    EXPECT_THROW(p.line({1, 2}, {1}), InvalidInput);
}

TEST(Plot, WritesAPngThatImageMagickCanRead) {
    const auto path = (std::filesystem::temp_directory_path() / "tomodem_plot_test.png").string();
    Plot p("Radius histogram", "r (um)", "count", 640, 480);
    p.bars({250, 260, 270}, {4, 9, 3}, 9);
    p.line({245, 275}, {2, 8}, "nominal");
    p.write_png(path);
    ASSERT_TRUE(std::filesystem::exists(path));
    if (std::system("command -v identify >/dev/null 2>&1") == 0) {
        const std::string cmd = "identify -format '%w %h' " + path + " > " + path + ".txt";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        std::ifstream in(path + ".txt");
        int w = 0, h = 0;
        in >> w >> h;
        EXPECT_EQ(w, 640);
        EXPECT_EQ(h, 480);
    }
    std::filesystem::remove(path);
    std::filesystem::remove(path + ".txt");
}

// The IDAT stream inflates back to the rows (filter byte 0 + RGB) it was made of,
// and a plot's flat colours deflate far below the raw size.
TEST(Png, DeflatedRowsInflateBackToThePixels) {
    Plot p("Radius histogram", "r (um)", "count", 800, 560);
    p.bars({250, 260, 270}, {4, 9, 3}, 9, "counts");
    const auto rgb = p.render();
    const auto png = encode_png_rgb(rgb, 800, 560);
    // signature (8) + IHDR (4 + 4 + 13 + 4) = 33, then IDAT
    ASSERT_EQ(std::string(png.begin() + 37, png.begin() + 41), "IDAT");
    const std::size_t n = (std::size_t(png[33]) << 24) | (std::size_t(png[34]) << 16) | (std::size_t(png[35]) << 8) | png[36];
    std::vector<std::uint8_t> raw(rgb.size() + 560);
    uLongf rn = raw.size();
    ASSERT_EQ(uncompress(raw.data(), &rn, png.data() + 41, static_cast<uLong>(n)), Z_OK);
    ASSERT_EQ(rn, raw.size());
    for (int y = 0; y < 560; ++y) {
        ASSERT_EQ(raw[y * (800 * 3 + 1)], 0) << "row " << y;
        ASSERT_TRUE(std::equal(rgb.begin() + y * 2400, rgb.begin() + (y + 1) * 2400, raw.begin() + y * 2401 + 1)) << "row " << y;
    }
    EXPECT_LT(png.size(), rgb.size() / 20);
}

// Points without a label under a labelled line share the line's colour; the next
// labelled series takes the next palette colour.
TEST(Plot, UnlabelledPointsKeepTheirLinesColour) {
    Plot p("eta", "eps", "eta", 400, 300);
    p.line({1, 2}, {1, 2}, "type I");
    p.points({1, 2}, {1.5, 2.5});
    p.line({1, 2}, {3, 4}, "type II");
    p.points({1, 2}, {3.5, 4.5});
    const auto px = p.render();
    auto count = [&](int r, int g, int b) {
        std::size_t n = 0;
        for (std::size_t i = 0; i < px.size(); i += 3) n += px[i] == r && px[i + 1] == g && px[i + 2] == b;
        return n;
    };
    EXPECT_GT(count(31, 119, 180), 0u);   // palette[0]: type I, line and points
    EXPECT_GT(count(214, 39, 40), 0u);    // palette[1]: type II, line and points
    EXPECT_EQ(count(44, 160, 44), 0u);    // palette[2] unused: points took no colour of their own
    EXPECT_EQ(count(255, 127, 14), 0u);   // palette[3] unused
}
