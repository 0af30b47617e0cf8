// PNG files through libpng's simplified API.
#include "shapes/player.hpp"

#include <png.h>

namespace shapes::player {

bool write_png(const std::string& path, const Frame& frame, std::string& error) {
    if (frame.width <= 0 || frame.height <= 0 ||
        frame.rgba.size() != size_t(frame.width) * size_t(frame.height) * 4) {
        error = "write_png: the frame is empty or its size does not match";
        return false;
    }
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(frame.width);
    image.height = png_uint_32(frame.height);
    image.format = PNG_FORMAT_RGBA;
    if (!png_image_write_to_file(&image, path.c_str(), 0, frame.rgba.data(), 0, nullptr)) {
        error = "cannot write '" + path + "': " + image.message;
        return false;
    }
    return true;
}

bool read_png(const std::string& path, Frame& frame, std::string& error) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) {
        error = "cannot read '" + path + "': " + image.message;
        return false;
    }
    image.format = PNG_FORMAT_RGBA;
    frame.width = int(image.width);
    frame.height = int(image.height);
    frame.rgba.assign(PNG_IMAGE_SIZE(image), 0);
    if (!png_image_finish_read(&image, nullptr, frame.rgba.data(), 0, nullptr)) {
        error = "cannot read '" + path + "': " + image.message;
        png_image_free(&image);
        return false;
    }
    return true;
}

} // namespace shapes::player
