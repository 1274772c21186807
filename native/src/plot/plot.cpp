// Rendering of tomodem::Plot: axes with "nice" ticks (1, 2, 5 x 10^n on linear
// axes, decades on log axes), series clipped to the frame, a legend.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "font5x7.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/plot.hpp"

namespace tomodem {

namespace {

using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14}, {148, 103, 189}, {23, 190, 207}};
constexpr int kScale = 2;  // font pixels per glyph pixel
constexpr int kGlyphW = 6 * kScale, kGlyphH = 8 * kScale;

struct Canvas {
    int w, h;
    std::vector<std::uint8_t> px;
    Canvas(int w_, int h_) : w(w_), h(h_), px(static_cast<std::size_t>(w_) * h_ * 3, 255) {}
    void set(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= w || y >= h) return;
        auto* p = &px[(static_cast<std::size_t>(y) * w + x) * 3];
        p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
    void rect(int x0, int y0, int x1, int y1, Rgb c) {
        if (x0 > x1) std::swap(x0, x1);
        if (y0 > y1) std::swap(y0, y1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) set(x, y, c);
    }
    void line(int x0, int y0, int x1, int y1, Rgb c, int thick = 1) {
        const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
        const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
        int err = dx + dy;
        for (int guard = 0; guard < 100000; ++guard) {
            rect(x0 - thick / 2, y0 - thick / 2, x0 + (thick - 1) / 2, y0 + (thick - 1) / 2, c);
            if (x0 == x1 && y0 == y1) break;
            const int e2 = 2 * err;
            if (e2 >= dy) err += dy, x0 += sx;
            if (e2 <= dx) err += dx, y0 += sy;
        }
    }
    void text(int x, int y, const std::string& s, Rgb c = {0, 0, 0}) {
        for (unsigned char ch : s) {
            if (ch < 32 || ch > 126) ch = '?';
            const auto& g = plot_detail::kFont5x7[ch - 32];
            for (int col = 0; col < 5; ++col)
                for (int row = 0; row < 7; ++row)
                    if (g[col] >> row & 1) rect(x + col * kScale, y + row * kScale, x + col * kScale + kScale - 1, y + row * kScale + kScale - 1, c);
            x += kGlyphW;
        }
    }
    static int text_width(const std::string& s) { return static_cast<int>(s.size()) * kGlyphW; }
};

std::string tick_label(double v) {
    char buf[32];
    if (v == 0) return "0";
    const double a = std::fabs(v);
    if (a >= 1e5 || a < 1e-3) std::snprintf(buf, sizeof buf, "%.0e", v);
    else std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::vector<double> nice_ticks(double lo, double hi, bool log) {
    std::vector<double> t;
    if (log) {
        for (double e = std::floor(lo); e <= std::ceil(hi) + 1e-9; e += 1) if (e >= lo - 1e-9 && e <= hi + 1e-9) t.push_back(e);
        return t;
    }
    const double span = hi - lo;
    const double raw = span / 6;
    const double mag = std::pow(10, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
        step = m * mag;
        if (step >= raw) break;
    }
    for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) t.push_back(std::fabs(v) < step * 1e-9 ? 0 : v);
    return t;
}

}  // namespace

Plot::Plot(std::string title, std::string x_label, std::string y_label, int width, int height)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)), width_(width), height_(height) {
    if (width < 200 || height < 150 || width > 10000 || height > 10000) throw InvalidInput("plot size must be 200x150 to 10000x10000");
}

void Plot::add(Series s) {
    if (s.x.size() != s.y.size()) throw InvalidInput("plot '" + title_ + "': x and y of series '" + s.label + "' differ in length");
    // An unlabelled series right after another is drawn in that one's colour
    // (the points under a labelled mean line, say); every labelled or first
    // series takes the palette's next colour.
    if (s.label.empty() && !series_.empty()) {
        s.colour = series_.back().colour;
    } else {
        s.colour = kPalette[colours_used_++ % std::size(kPalette)];
    }
    series_.push_back(std::move(s));
}
void Plot::line(const std::vector<double>& x, const std::vector<double>& y, const std::string& label) { add({Kind::Line, x, y, 0, label, {}}); }
void Plot::points(const std::vector<double>& x, const std::vector<double>& y, const std::string& label) { add({Kind::Points, x, y, 0, label, {}}); }
void Plot::bars(const std::vector<double>& c, const std::vector<double>& h, double w, const std::string& label) { add({Kind::Bars, c, h, w, label, {}}); }

std::vector<std::uint8_t> Plot::render() const {
    Canvas cv(width_, height_);
    auto tx = [&](double v) { return log_x_ ? (v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v; };
    auto ty = [&](double v) { return log_y_ ? (v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v; };
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& s : series_) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            const double hw = s.kind == Kind::Bars ? s.bar_width / 2 : 0;
            for (double xv : {tx(s.x[i] - hw), tx(s.x[i] + hw)}) if (std::isfinite(xv)) x0 = std::min(x0, xv), x1 = std::max(x1, xv);
            const double yv = ty(s.y[i]);
            if (std::isfinite(yv)) y0 = std::min(y0, yv), y1 = std::max(y1, yv);
            if (s.kind == Kind::Bars && !log_y_) y0 = std::min(y0, 0.0);
        }
    }
    if (!std::isfinite(x0)) x0 = 0, x1 = 1;
    if (!std::isfinite(y0)) y0 = 0, y1 = 1;
    if (x1 - x0 < 1e-300) x0 -= 0.5, x1 += 0.5;
    if (y1 - y0 < 1e-300) y0 -= 0.5, y1 += 0.5;
    const double ypad = (y1 - y0) * 0.05;
    if (!(log_y_ == false && y0 == 0.0)) y0 -= ypad;
    y1 += ypad;

    const int left = 10 * kGlyphW, right = width_ - 20, top = 3 * kGlyphH, bottom = height_ - 3 * kGlyphH;
    auto px = [&](double v) { return left + static_cast<int>(std::lround((v - x0) / (x1 - x0) * (right - left))); };
    auto py = [&](double v) { return bottom - static_cast<int>(std::lround((v - y0) / (y1 - y0) * (bottom - top))); };
    const Rgb grid{225, 225, 225}, black{0, 0, 0};
    for (double t : nice_ticks(x0, x1, log_x_)) {
        const int X = px(t);
        cv.line(X, top, X, bottom, grid);
        cv.line(X, bottom, X, bottom + 5, black);
        const std::string l = tick_label(log_x_ ? std::pow(10, t) : t);
        cv.text(X - Canvas::text_width(l) / 2, bottom + 8, l);
    }
    for (double t : nice_ticks(y0, y1, log_y_)) {
        const int Y = py(t);
        cv.line(left, Y, right, Y, grid);
        cv.line(left - 5, Y, left, Y, black);
        const std::string l = tick_label(log_y_ ? std::pow(10, t) : t);
        cv.text(left - 8 - Canvas::text_width(l), Y - kGlyphH / 2 + 2, l);
    }
    cv.text((width_ - Canvas::text_width(title_)) / 2, kGlyphH / 2, title_);
    cv.text((left + right - Canvas::text_width(x_label_)) / 2, height_ - kGlyphH - 4, x_label_);
    cv.text(4, top - kGlyphH - 4, y_label_);

    auto inside = [&](int X, int Y) { return X >= left && X <= right && Y >= top && Y <= bottom; };
    for (const auto& s : series_) {
        if (s.kind == Kind::Bars) {
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                const double xa = tx(s.x[i] - s.bar_width / 2), xb = tx(s.x[i] + s.bar_width / 2), yv = ty(s.y[i]);
                if (!std::isfinite(xa) || !std::isfinite(xb) || !std::isfinite(yv)) continue;
                const double base = log_y_ ? y0 : std::max(y0, 0.0);
                cv.rect(std::max(px(xa), left), std::min(py(yv), bottom), std::min(px(xb) - 1, right), py(base), s.colour);
            }
        } else if (s.kind == Kind::Points) {
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                const double xv = tx(s.x[i]), yv = ty(s.y[i]);
                if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
                const int X = px(xv), Y = py(yv);
                if (inside(X, Y)) cv.rect(X - 3, Y - 3, X + 3, Y + 3, s.colour);
            }
        } else {
            bool have = false;
            int PX = 0, PY = 0;
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                const double xv = tx(s.x[i]), yv = ty(s.y[i]);
                if (!std::isfinite(xv) || !std::isfinite(yv)) { have = false; continue; }
                const int X = std::clamp(px(xv), left, right), Y = std::clamp(py(yv), top, bottom);
                if (have) cv.line(PX, PY, X, Y, s.colour, 2);
                PX = X, PY = Y, have = true;
            }
        }
    }
    cv.line(left, top, left, bottom, black);
    cv.line(left, bottom, right, bottom, black);
    cv.line(right, top, right, bottom, black);
    cv.line(left, top, right, top, black);
    int ly = top + 8;
    for (const auto& s : series_) {
        if (s.label.empty()) continue;
        const int lx = right - 12 - Canvas::text_width(s.label) - 30;
        cv.rect(lx, ly + 4, lx + 20, ly + kGlyphH - 6, s.colour);
        cv.text(lx + 28, ly, s.label);
        ly += kGlyphH + 4;
    }
    return cv.px;
}

void Plot::write_png(const std::string& path) const {
    const auto png = encode_png_rgb(render(), width_, height_);
    write_file_atomic(path, std::string(png.begin(), png.end()));
}

}  // namespace tomodem
