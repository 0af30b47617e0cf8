// SPIR-V for the shaders the GLSL and HLSL backends emit, produced in process
// with the real libraries: glslang compiles, SPIRV-Tools validates, optimises
// and disassembles. Nothing here shells out. Invariants:
//  - compile() behaves like `glslangValidator -V` (GLSL) and
//    `glslangValidator -D -V -S <stage> -e <entry>` (HLSL): Vulkan 1.0 client,
//    SPIR-V 1.0 target, same messages, same link and IO mapping, same HLSL
//    legalisation. For the same source it returns the same words as the tool,
//    so an in-process result and a golden checked by the tool never disagree.
//    One deliberate difference: an HLSL source without the entry function is
//    an error here, where the tool warns and writes an empty shader.
//    Like the tool it maps nothing automatically: GLSL needs explicit
//    `layout(location=N)` on stage inputs/outputs and `layout(binding=N)` on
//    uniform blocks; HLSL input locations follow declaration order unless
//    `[[vk::location(N)]]` says otherwise, and cbuffers without `register(bN)`
//    all land on binding 0.
//  - validate() and optimize_size() use Vulkan 1.0 rules
//    (`spirv-val --target-env vulkan1.0`), stricter than plain `spirv-val`.
//  - optimize_size() never returns ok=true with words that fail validate().
//  - glslang is initialised once per process on first use and never
//    finalised (see spirv.cpp). Every function may be called from several
//    threads at once; each call owns its glslang and SPIRV-Tools objects.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace shapes::spirv {

enum class Language { Glsl, Hlsl };
enum class Stage { Vertex, Fragment };

struct Module {
    bool ok = false;
    std::vector<uint32_t> words; // empty unless ok
    std::string log;             // compiler or tool messages; may be non-empty when ok (warnings)
};

// GLSL 4.50 core (the source carries its #version line) or HLSL in shader
// model 5 style. `entry` names the SPIR-V entry point; for HLSL it is also the
// source function to compile, for GLSL the source function is always main().
// Errors name the line as `ERROR: 0:<line>: ...` (string 0 is the source).
Module compile(std::string_view source, Language lang, Stage stage,
               const std::string& entry = "main");

// `spirv-val --target-env vulkan1.0` through spvtools::SpirvTools::Validate.
// Returns "" when valid, otherwise the validator's messages as spirv-val
// prints them (`error: line N: ...`, often followed by the instruction).
std::string validate(const std::vector<uint32_t>& words);

// spvtools::Optimizer with RegisterSizePasses() (`spirv-opt -Os`). The input
// is validated first; the result is validated again and ok=false if it fails.
Module optimize_size(const std::vector<uint32_t>& words);

// `spirv-dis` text (indented, friendly names). A module that cannot be
// disassembled yields the messages as assembly comment lines (`; error: ...`).
std::string disassemble(const std::vector<uint32_t>& words);

// The bytes of a .spv file: each word little-endian, whatever the host order.
std::vector<uint8_t> to_bytes(const std::vector<uint32_t>& words);

} // namespace shapes::spirv
