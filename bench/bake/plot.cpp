#include "plot.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>

namespace bake_bench::plot {

namespace {

// 5x7 glyphs, one row per entry, the leftmost pixel in bit 4.
using Glyph = std::array<uint8_t, 7>;

const Glyph* glyph(char c) {
    static const std::pair<char, Glyph> font[] = {
        {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
        {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
        {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
        {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
        {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
        {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
        {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
        {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
        {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
        {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
        {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
        {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
        {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
        {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
        {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
        {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
        {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
        {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
        {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
        {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
        {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
        {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
        {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
        {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
        {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
        {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
        {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
        {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
        {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
        {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
        {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
        {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
        {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
        {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
        {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
        {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
        {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
        {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
        {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
        {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
        {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
        {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
        {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}},
        {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
        {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
        {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
        {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
        {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
        {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
        {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    };
    const char u = char(std::toupper(static_cast<unsigned char>(c)));
    for (const auto& [ch, g] : font)
        if (ch == u) return &g;
    return nullptr;
}

constexpr int advance = 6; // 5 columns and one of space

// A round step for about `ticks` ticks up to `max`: 1, 2 or 5 times a power of 10.
long tick_step(long max, int ticks) {
    long step = 1;
    while (true) {
        for (long m : {1L, 2L, 5L})
            if (max / (step * m) <= ticks) return step * m;
        step *= 10;
    }
}

} // namespace

Image::Image(int width, int height, Rgb bg)
    : w_(width), h_(height), px_(size_t(width) * height * 3) {
    for (size_t i = 0; i < px_.size(); i += 3) {
        px_[i] = bg.r;
        px_[i + 1] = bg.g;
        px_[i + 2] = bg.b;
    }
}

void Image::set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    uint8_t* p = &px_[(size_t(y) * w_ + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
}

void Image::fill(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, w_);
    y1 = std::min(y1, h_);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) set(x, y, c);
}

void Image::text(int x, int y, const std::string& s, Rgb c, int scale) {
    for (char ch : s) {
        const Glyph* g = glyph(ch);
        if (!g) g = glyph('?');
        for (int row = 0; row < 7; ++row)
            for (int col = 0; col < 5; ++col)
                if ((*g)[row] & (0x10 >> col))
                    fill(x + col * scale, y + row * scale, x + (col + 1) * scale,
                         y + (row + 1) * scale, c);
        x += advance * scale;
    }
}

int Image::text_width(const std::string& s, int scale) {
    return s.empty() ? 0 : (int(s.size()) * advance - 1) * scale;
}

std::string Image::write_png(const std::string& path) const {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return path + ": " + std::strerror(errno);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, nullptr);
        std::fclose(f);
        return path + ": libpng could not allocate its structures";
    }
    std::vector<png_const_bytep> rows(static_cast<size_t>(h_));
    for (int y = 0; y < h_; ++y) rows[size_t(y)] = &px_[size_t(y) * w_ * 3];
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        return path + ": libpng failed to write the image";
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(w_), png_uint_32(h_), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_rows(png, const_cast<png_bytepp>(rows.data()), png_uint_32(h_));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) return path + ": " + std::strerror(errno);
    return {};
}

void bar_chart(Image& img, int x, int y, int w, int h, const Histogram& hist, Rgb bar, int cap) {
    const Rgb ink{0, 0, 0}, grid{220, 220, 220}, grey{110, 110, 110};
    const int s = 2; // font scale
    const int left = 60, right = 16, top = 12 + Image::text_height(s) + 14,
              bottom = 14 + Image::text_height(s) + 8;
    img.text(x + left, y + 12, hist.title, ink, s);
    const int px0 = x + left, px1 = x + w - right, py0 = y + top, py1 = y + h - bottom;

    // Bins: every value from the smallest to min(largest, cap); the last one
    // pools everything above cap.
    std::vector<std::pair<std::string, long>> bins;
    if (!hist.counts.empty()) {
        const int lo = std::min({hist.counts.begin()->first, 1, cap});
        const int hi = std::min(hist.counts.rbegin()->first, cap);
        for (int v = lo; v <= hi; ++v) bins.push_back({std::to_string(v), 0});
        for (const auto& [v, n] : hist.counts) bins[size_t(std::min(v, cap) - lo)].second += n;
        if (hist.counts.rbegin()->first > cap) bins.back().first += "+";
    }
    long max = 0;
    for (const auto& b : bins) max = std::max(max, b.second);
    if (bins.empty() || max == 0) {
        img.vline(px0, py0, py1 + 1, ink);
        img.hline(px0, px1, py1, ink);
        img.text(px0 + 20, (py0 + py1) / 2, "NO DATA", grey, s);
        return;
    }
    const long step = tick_step(max, 5);
    const long ymax = ((max + step - 1) / step) * step + (max % step == 0 ? step / 2 : 0);
    const double span = double(py1 - py0 - Image::text_height(1) - 6); // room for counts
    auto ypix = [&](long c) { return py1 - int(double(c) / double(ymax) * span + 0.5); };
    for (long t = 0; t <= ymax; t += step) {
        const int yy = ypix(t);
        if (t) img.hline(px0 + 1, px1, yy, grid);
        img.hline(px0 - 5, px0, yy, ink);
        const std::string label = std::to_string(t);
        img.text(px0 - 8 - Image::text_width(label, s), yy - Image::text_height(s) / 2, label, ink,
                 s);
    }
    const double slot = double(px1 - px0) / double(bins.size());
    const int bw = std::max(1, int(slot * 0.7));
    // Label every k-th bin when the labels would overlap.
    int every = 1;
    int widest = 0;
    for (const auto& b : bins) widest = std::max(widest, Image::text_width(b.first, s));
    while (double(widest + 6) > slot * every) ++every;
    for (size_t i = 0; i < bins.size(); ++i) {
        const int cx = px0 + int(slot * (double(i) + 0.5));
        const int top_y = ypix(bins[i].second);
        img.fill(cx - bw / 2, top_y, cx - bw / 2 + bw, py1, bar);
        img.vline(cx, py1, py1 + 5, ink);
        if ((bins.size() - 1 - i) % size_t(every) == 0) // the last one always
            img.text(cx - Image::text_width(bins[i].first, s) / 2, py1 + 9, bins[i].first, ink, s);
        if (bins[i].second) {
            const std::string c = std::to_string(bins[i].second);
            if (Image::text_width(c) <= int(slot))
                img.text(cx - Image::text_width(c) / 2, top_y - Image::text_height() - 3, c, grey);
        }
    }
    img.vline(px0, py0, py1 + 1, ink);
    img.hline(px0, px1, py1, ink);
}

} // namespace bake_bench::plot
