// Bar charts of histograms into an RGB pixel buffer, written as PNG through
// libpng. The text (titles, tick labels) is a hand-made 5x7 bitmap font:
// digits, capital letters (lower case is drawn as upper case) and a few signs.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace bake_bench::plot {

struct Rgb {
    uint8_t r = 0, g = 0, b = 0;
};

class Image {
  public:
    Image(int width, int height, Rgb background = {255, 255, 255});
    int width() const { return w_; }
    int height() const { return h_; }
    void set(int x, int y, Rgb c);
    void fill(int x0, int y0, int x1, int y1, Rgb c); // [x0, x1) x [y0, y1), clipped
    void hline(int x0, int x1, int y, Rgb c) { fill(x0, y, x1, y + 1, c); }
    void vline(int x, int y0, int y1, Rgb c) { fill(x, y0, x + 1, y1, c); }
    // Text with its top left corner at (x, y); each font pixel is scale x scale.
    void text(int x, int y, const std::string& s, Rgb c, int scale = 1);
    static int text_width(const std::string& s, int scale = 1);
    static int text_height(int scale = 1) { return 7 * scale; }
    // Writes the image as an 8-bit RGB PNG; returns an error message, empty on success.
    std::string write_png(const std::string& path) const;

  private:
    int w_, h_;
    std::vector<uint8_t> px_; // RGB, rows top to bottom
};

// One histogram: how many times each value occurred (value -> count).
struct Histogram {
    std::string title;
    std::map<int, long> counts;
};

// Draws `h` as a bar chart in the panel [x, x + w) x [y, y + h): title on
// top, one bar per value from the smallest to the largest (values above
// `cap` pooled into one bar labelled "cap+"), each bar's count above it, the
// values under the x axis, and y ticks at round counts.
void bar_chart(Image& img, int x, int y, int w, int h, const Histogram& hist, Rgb bar, int cap);

} // namespace bake_bench::plot
