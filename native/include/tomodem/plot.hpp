// Plots as PNG files, with no dependency beyond the C++ library: line, scatter
// and bar (histogram) series on linear or log axes, ticks and labels drawn
// with a built-in 5x7 bitmap font, written as a deflated PNG. An unlabelled
// series added right after another keeps that one's colour.
// For the figures a reader expects from the CLI (displacement histograms,
// eta against epsilon, profiles); ImageJ draws its own Plot windows.
//
//   tomodem::Plot p("Radius histogram", "r (um)", "count");
//   p.bars(centres, counts, 0.9 * bin_width);
//   p.line(xs, nominal, "nominal");
//   p.write_png("radius_histogram.png");
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tomodem {

class Plot {
public:
    Plot(std::string title, std::string x_label, std::string y_label, int width = 800, int height = 560);

    void line(const std::vector<double>& x, const std::vector<double>& y, const std::string& label = {});
    void points(const std::vector<double>& x, const std::vector<double>& y, const std::string& label = {});
    void bars(const std::vector<double>& centres, const std::vector<double>& heights, double bar_width,
              const std::string& label = {});
    void log_x(bool on = true) { log_x_ = on; }
    void log_y(bool on = true) { log_y_ = on; }

    // RGB pixels, row-major, top row first.
    std::vector<std::uint8_t> render() const;
    void write_png(const std::string& path) const;

    int width() const { return width_; }
    int height() const { return height_; }

private:
    enum class Kind { Line, Points, Bars };
    struct Series {
        Kind kind;
        std::vector<double> x, y;
        double bar_width = 0.0;
        std::string label;
        std::array<std::uint8_t, 3> colour;
    };
    void add(Series s);
    std::string title_, x_label_, y_label_;
    int width_, height_;
    bool log_x_ = false, log_y_ = false;
    std::vector<Series> series_;
    std::size_t colours_used_ = 0;
};

// Encodes RGB pixels as a PNG (8-bit RGB, filter 0, zlib deflate).
std::vector<std::uint8_t> encode_png_rgb(const std::vector<std::uint8_t>& rgb, int width, int height);

}  // namespace tomodem
