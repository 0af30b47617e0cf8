// `shapesc bake` and `shapesc info` (lang-spec/bake.md).
//
// bake: the model is compiled to its two C++ headers (point and interval) in
// a build folder; runtime/bake/program/unit.cpp is compiled against them,
// once per unit (each holds some patches' kernels), the units at the same
// time, with the C++ compiler this shapesc
// was configured with and linked with the shapes_bake_main, shapes_bake and
// shapes_object libraries of the same build tree (paths
// recorded at configure time, compiler/driver/CMakeLists.txt); the program
// runs, writes the .shobj and the report, and its exit status is the
// command's. The build folder is temporary unless --keep-build names one,
// and is kept (and named) when the generated code fails to compile, which
// is a bug of shapesc, not of the model.
//
// info: reads a .shobj and prints shobj::info_report.
#pragma once

#include <string>

#include "driver.hpp"

namespace shapes::driver {

struct BakeRequest {
    Request model;          // input, -I, -D, --module (target and dumps unused)
    std::string output;     // -o OUT.shobj
    std::string json;       // --json REPORT.json (empty: none)
    std::string object;     // --object NAME (empty: every object with CSG)
    std::string keep_build; // --keep-build DIR (empty: a temporary folder)
    bool quiet = false;     // no progress line
    uint64_t verify = 0;    // --verify N: sampled certification check (0: none)
    // The bake's limits, passed on to the bake program when set (0: its default).
    uint64_t max_depth = 0, max_boxes = 0, max_conv_depth = 0, max_proof_depth = 0;
    int conv_refine = -1;      // bisection steps lengthening a convergence region (-1: default)
    bool wide_starts = false;  // start points kept in double precision (bake::Options)
    bool fixed_starts = false; // no start slopes (bake::Options::start_slopes off)
    double time_limit = 0;     // seconds per pair stage
    int units = 0; // --units N: translation units of the bake program (0: by size and cores)
};

// Exit status: 0 certified, 3 written with unresolved pairs, 1 error.
int bake(const BakeRequest& request);

// Exit status: 0, or 1 with a message on stderr for a file that is not a
// valid .shobj.
int info(const std::string& path);

} // namespace shapes::driver
