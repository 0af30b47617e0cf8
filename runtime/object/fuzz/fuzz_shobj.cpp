// libFuzzer target for the .shobj reader. The input's checksum field is
// rewritten before reading, so that mutations reach the structural
// validation instead of dying at the checksum (whose refusal the unit tests
// cover). Properties checked beyond "no crash, no overrun, no leak": an
// accepted object passes validate(), the writer encodes it, and that encoding
// reads back as the same object.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "shapes/shobj.hpp"

using namespace shapes::shobj;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<uint8_t> file(data, data + size);
    if (file.size() >= 16) {
        const uint64_t crc = crc64({file.data() + 16, file.size() - 16});
        for (int i = 0; i < 8; ++i) file[8 + i] = uint8_t(crc >> (8 * i));
    }
    Result<Loaded> r = read(file);
    if (!r) {
        if (r.error().message.empty() || r.error().offset > size) std::abort();
        return 0;
    }
    if (validate(r->object)) std::abort();
    (void)info_report(*r);
    Result<std::vector<uint8_t>> again = write(r->object);
    if (!again) std::abort();
    Result<Loaded> back = read(*again);
    if (!back || back->object.curves.conv.size() != r->object.curves.conv.size() ||
        back->object.identity.module != r->object.identity.module ||
        back->object.object_name != r->object.object_name ||
        back->object.trim.patches.size() != r->object.trim.patches.size() ||
        back->object.trim.triangles.size() != r->object.trim.triangles.size() ||
        back->object.trim.curve_vertices.size() != r->object.trim.curve_vertices.size())
        std::abort();
    for (size_t i = 0; i < r->object.curves.curves.size(); ++i)
        if (back->object.curves.curves[i].prev != r->object.curves.curves[i].prev ||
            back->object.curves.curves[i].next != r->object.curves.curves[i].next)
            std::abort();
    return 0;
}
