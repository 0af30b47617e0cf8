// shapes::spirv against the real glslang and SPIRV-Tools: shaders shaped like
// the ones the GLSL and HLSL backends emit compile, validate, shrink under the
// size passes and still validate; errors come back as logs, not crashes; and
// the in-process compiler returns exactly the words glslangValidator writes.
#include "back/spirv/spirv.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace spirv = shapes::spirv;

namespace {

// A tessellated patch instance: barycentric vertex attribute, per-instance
// parameter-space triangle and patch id; the position is evaluated per patch.
constexpr const char* kGlslVertex = R"(#version 450 core
layout(location = 0) in vec3 bary;
layout(location = 1) in vec2 p0;
layout(location = 2) in vec2 p1;
layout(location = 3) in vec2 p2;
layout(location = 4) in int patch_id;

layout(std140, set = 0, binding = 0) uniform Frame {
    mat4 model;
    mat4 view_proj;
    mat4 normal_matrix;
} frame;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) flat out int v_patch;

void main() {
    vec2 uv = bary.x * p0 + bary.y * p1 + bary.z * p2;
    float u = uv.x * 6.28318530718;
    float v = uv.y * 3.14159265359;
    vec3 p;
    vec3 n;
    switch (patch_id) {
    case 0: // unit sphere
        p = vec3(sin(v) * cos(u), sin(v) * sin(u), cos(v));
        n = p;
        break;
    case 1: { // torus R = 1, r = 0.25
        const float t0 = 1.0 + 0.25 * cos(v * 2.0);
        p = vec3(t0 * cos(u), t0 * sin(u), 0.25 * sin(v * 2.0));
        n = vec3(cos(v * 2.0) * cos(u), cos(v * 2.0) * sin(u), sin(v * 2.0));
        break;
    }
    default: // flat cap
        p = vec3(uv, 0.0);
        n = vec3(0.0, 0.0, 1.0);
        break;
    }
    gl_Position = frame.view_proj * frame.model * vec4(p, 1.0);
    v_normal = normalize((frame.normal_matrix * vec4(n, 0.0)).xyz);
    v_uv = uv;
    v_patch = patch_id;
}
)";

constexpr const char* kGlslFragment = R"(#version 450 core
layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) flat in int v_patch;

layout(std140, set = 0, binding = 1) uniform Material {
    vec4 base_color;
    vec4 light_dir;
} material;

layout(location = 0) out vec4 frag_color;

void main() {
    float lambert = max(dot(normalize(v_normal), normalize(material.light_dir.xyz)), 0.0);
    float checker = mod(floor(v_uv.x * 8.0) + floor(v_uv.y * 8.0), 2.0);
    vec3 tint = (v_patch & 1) == 0 ? vec3(1.0) : vec3(0.8, 0.9, 1.0);
    frag_color = vec4(material.base_color.rgb * tint * (0.2 + 0.8 * lambert) * (0.9 + 0.1 * checker),
                      material.base_color.a);
}
)";

// The same vertex stage in HLSL. Input locations follow member order
// (bary 0, p0 1, p1 2, p2 3, patch_id 4), not the TEXCOORD numbers.
constexpr const char* kHlslVertex = R"(
cbuffer Frame : register(b0) {
    float4x4 model;
    float4x4 view_proj;
    float4x4 normal_matrix;
};

struct VS_IN {
    float3 bary : POSITION;
    float2 p0 : TEXCOORD0;
    float2 p1 : TEXCOORD1;
    float2 p2 : TEXCOORD2;
    int patch_id : TEXCOORD3;
};

struct VS_OUT {
    float4 position : SV_Position;
    float3 normal : NORMAL;
    float2 uv : TEXCOORD0;
    nointerpolation int patch_id : TEXCOORD1;
};

VS_OUT main(VS_IN v) {
    float2 uv = v.bary.x * v.p0 + v.bary.y * v.p1 + v.bary.z * v.p2;
    float a = uv.x * 6.28318530718;
    float b = uv.y * 3.14159265359;
    float3 p;
    float3 n;
    switch (v.patch_id) {
    case 0:
        p = float3(sin(b) * cos(a), sin(b) * sin(a), cos(b));
        n = p;
        break;
    case 1: {
        float t0 = 1.0 + 0.25 * cos(b * 2.0);
        p = float3(t0 * cos(a), t0 * sin(a), 0.25 * sin(b * 2.0));
        n = float3(cos(b * 2.0) * cos(a), cos(b * 2.0) * sin(a), sin(b * 2.0));
        break;
    }
    default:
        p = float3(uv, 0.0);
        n = float3(0.0, 0.0, 1.0);
        break;
    }
    VS_OUT o;
    o.position = mul(view_proj, mul(model, float4(p, 1.0)));
    o.normal = normalize(mul(normal_matrix, float4(n, 0.0)).xyz);
    o.uv = uv;
    o.patch_id = v.patch_id;
    return o;
}
)";

std::size_t byte_size(const std::vector<uint32_t>& words) {
    return words.size() * 4;
}

// Compiles, validates, optimises for size, and checks the smaller module
// still validates. Returns the unoptimised words.
std::vector<uint32_t> compile_validate_optimise(const char* source, spirv::Language lang,
                                                spirv::Stage stage) {
    const spirv::Module module = spirv::compile(source, lang, stage);
    EXPECT_TRUE(module.ok) << module.log;
    EXPECT_FALSE(module.words.empty());
    if (!module.ok) return {};
    EXPECT_EQ(spirv::validate(module.words), "") << spirv::disassemble(module.words);

    const spirv::Module small = spirv::optimize_size(module.words);
    EXPECT_TRUE(small.ok) << small.log;
    EXPECT_LT(byte_size(small.words), byte_size(module.words));
    EXPECT_EQ(spirv::validate(small.words), "") << spirv::disassemble(small.words);
    return module.words;
}

// Index of the first instruction with `opcode`, or 0 when there is none
// (index 0 is the header, never an instruction).
std::size_t find_instruction(const std::vector<uint32_t>& words, uint32_t opcode) {
    std::size_t at = 5; // past the five header words
    while (at < words.size()) {
        const uint32_t count = words[at] >> 16;
        if ((words[at] & 0xffffu) == opcode) return at;
        if (count == 0) break;
        at += count;
    }
    return 0;
}

constexpr uint32_t kOpStore = 62;

} // namespace

TEST(Spirv, GlslVertexCompilesValidatesAndShrinks) {
    const auto words =
        compile_validate_optimise(kGlslVertex, spirv::Language::Glsl, spirv::Stage::Vertex);
    ASSERT_FALSE(words.empty());
    EXPECT_EQ(words[0], 0x07230203u); // SPIR-V magic
    EXPECT_EQ(words[1], 0x00010000u); // SPIR-V 1.0
    const std::string text = spirv::disassemble(words);
    EXPECT_NE(text.find("OpEntryPoint Vertex %main \"main\""), std::string::npos) << text;
    EXPECT_NE(text.find("OpSwitch"), std::string::npos) << text;
    EXPECT_NE(text.find("OpDecorate %patch_id Location 4"), std::string::npos) << text;
}

TEST(Spirv, GlslFragmentCompilesValidatesAndShrinks) {
    const auto words =
        compile_validate_optimise(kGlslFragment, spirv::Language::Glsl, spirv::Stage::Fragment);
    ASSERT_FALSE(words.empty());
    EXPECT_NE(spirv::disassemble(words).find("OpEntryPoint Fragment"), std::string::npos);
}

TEST(Spirv, HlslVertexCompilesValidatesAndShrinks) {
    const auto words =
        compile_validate_optimise(kHlslVertex, spirv::Language::Hlsl, spirv::Stage::Vertex);
    ASSERT_FALSE(words.empty());
    const std::string text = spirv::disassemble(words);
    EXPECT_NE(text.find("OpEntryPoint Vertex %main \"main\""), std::string::npos) << text;
    EXPECT_NE(text.find("BuiltIn Position"), std::string::npos) << text;
    // The generator relies on these: member order gives the location, and
    // nointerpolation becomes Flat.
    EXPECT_NE(text.find("OpDecorate %v_p0 Location 1"), std::string::npos) << text;
    EXPECT_NE(text.find("OpDecorate %v_patch_id Location 4"), std::string::npos) << text;
    EXPECT_NE(text.find("OpDecorate %_entryPointOutput_patch_id Flat"), std::string::npos) << text;
}

TEST(Spirv, HlslEntryPointOtherThanMain) {
    std::string source = kHlslVertex;
    source.replace(source.find("VS_OUT main("), 12, "VS_OUT vs_main(");
    const spirv::Module module =
        spirv::compile(source, spirv::Language::Hlsl, spirv::Stage::Vertex, "vs_main");
    ASSERT_TRUE(module.ok) << module.log;
    EXPECT_EQ(spirv::validate(module.words), "");
    EXPECT_NE(spirv::disassemble(module.words).find("\"vs_main\""), std::string::npos);

    const spirv::Module missing =
        spirv::compile(source, spirv::Language::Hlsl, spirv::Stage::Vertex, "main");
    EXPECT_FALSE(missing.ok);
    EXPECT_TRUE(missing.words.empty());
    EXPECT_NE(missing.log.find("main"), std::string::npos) << missing.log;
}

TEST(Spirv, GlslSyntaxErrorNamesTheLine) {
    const char* source = "#version 450 core\n"
                         "layout(location = 0) out vec4 color;\n"
                         "void main() {\n"
                         "    color = vec4(1.0)\n" // line 4: missing ';'
                         "}\n";
    const spirv::Module module =
        spirv::compile(source, spirv::Language::Glsl, spirv::Stage::Fragment);
    EXPECT_FALSE(module.ok);
    EXPECT_TRUE(module.words.empty());
    // glslang reports the token after the gap: the '}' on line 5.
    EXPECT_NE(module.log.find("ERROR: 0:5:"), std::string::npos) << module.log;
    EXPECT_NE(module.log.find("syntax error"), std::string::npos) << module.log;
}

TEST(Spirv, HlslErrorNamesTheLine) {
    const char* source = "float4 main() : SV_Position {\n"
                         "    return float4(1.0, 2.0, 3.0);\n" // line 2: too few components
                         "}\n";
    const spirv::Module module =
        spirv::compile(source, spirv::Language::Hlsl, spirv::Stage::Vertex);
    EXPECT_FALSE(module.ok);
    EXPECT_NE(module.log.find("ERROR: 0:2:"), std::string::npos) << module.log;
}

TEST(Spirv, VulkanRulesRequireBindingsAndLocations) {
    // Like glslangValidator -V: nothing is auto-mapped, the generator must
    // write explicit bindings and locations.
    const char* no_binding = "#version 450 core\n"
                             "layout(std140) uniform Frame { mat4 m; } frame;\n"
                             "void main() { gl_Position = frame.m[0]; }\n";
    const spirv::Module a = spirv::compile(no_binding, spirv::Language::Glsl, spirv::Stage::Vertex);
    EXPECT_FALSE(a.ok);
    EXPECT_NE(a.log.find("binding"), std::string::npos) << a.log;

    const char* no_location = "#version 450 core\n"
                              "in vec3 position;\n"
                              "void main() { gl_Position = vec4(position, 1.0); }\n";
    const spirv::Module b =
        spirv::compile(no_location, spirv::Language::Glsl, spirv::Stage::Vertex);
    EXPECT_FALSE(b.ok);
    EXPECT_NE(b.log.find("location"), std::string::npos) << b.log;
}

TEST(Spirv, CorruptWordFailsValidation) {
    const spirv::Module module =
        spirv::compile(kGlslVertex, spirv::Language::Glsl, spirv::Stage::Vertex);
    ASSERT_TRUE(module.ok) << module.log;

    // A structural corruption: the magic number.
    std::vector<uint32_t> bad_magic = module.words;
    bad_magic[0] = 0xdeadbeefu;
    const std::string magic = spirv::validate(bad_magic);
    EXPECT_NE(magic.find("error"), std::string::npos) << magic;
    EXPECT_NE(magic.find("magic"), std::string::npos) << magic;

    // A semantic one: an OpStore whose pointer and value are swapped.
    std::vector<uint32_t> bad_store = module.words;
    const std::size_t at = find_instruction(bad_store, kOpStore);
    ASSERT_NE(at, 0u);
    std::swap(bad_store[at + 1], bad_store[at + 2]);
    const std::string store = spirv::validate(bad_store);
    EXPECT_NE(store.find("error"), std::string::npos) << store;
    EXPECT_NE(store.find("OpStore"), std::string::npos) << store;

    // The optimiser refuses it too, with the validator's message.
    const spirv::Module optimised = spirv::optimize_size(bad_store);
    EXPECT_FALSE(optimised.ok);
    EXPECT_TRUE(optimised.words.empty());
    EXPECT_FALSE(optimised.log.empty());
}

TEST(Spirv, DisassembleReportsGarbageAsComments) {
    const std::string text = spirv::disassemble({0x12345678u, 1u, 2u});
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.rfind("; ", 0), 0u) << text;
}

TEST(Spirv, ToBytesIsLittleEndian) {
    const std::vector<uint8_t> bytes = spirv::to_bytes({0x07230203u, 0x00010000u});
    const std::vector<uint8_t> expected = {0x03, 0x02, 0x23, 0x07, 0x00, 0x00, 0x01, 0x00};
    EXPECT_EQ(bytes, expected);
}

TEST(Spirv, ConcurrentCompilesAgree) {
    const spirv::Module reference =
        spirv::compile(kGlslVertex, spirv::Language::Glsl, spirv::Stage::Vertex);
    ASSERT_TRUE(reference.ok) << reference.log;
    const spirv::Module reference_hlsl =
        spirv::compile(kHlslVertex, spirv::Language::Hlsl, spirv::Stage::Vertex);
    ASSERT_TRUE(reference_hlsl.ok) << reference_hlsl.log;

    constexpr int kThreads = 4;
    constexpr int kRounds = 5;
    std::vector<int> mismatches(kThreads, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int round = 0; round < kRounds; ++round) {
                const bool hlsl = (t + round) % 2 == 1;
                const spirv::Module m = spirv::compile(
                    hlsl ? kHlslVertex : kGlslVertex,
                    hlsl ? spirv::Language::Hlsl : spirv::Language::Glsl, spirv::Stage::Vertex);
                const auto& expected = hlsl ? reference_hlsl.words : reference.words;
                if (!m.ok || m.words != expected || !spirv::validate(m.words).empty()) {
                    ++mismatches[t];
                }
            }
        });
    }
    for (std::thread& thread : threads) thread.join();
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

// The tool and the library must agree word for word, so a golden checked by
// glslangValidator says the same as an in-process compile.
namespace {

std::vector<uint8_t> read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> run_glslang_validator(const std::string& arguments,
                                           const std::string& file_name, const char* source) {
    const std::filesystem::path dir =
        std::filesystem::path(testing::TempDir()) / ("shapes_spirv_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const std::filesystem::path input = dir / file_name;
    const std::filesystem::path output = dir / (file_name + ".spv");
    std::ofstream(input, std::ios::binary) << source;
    std::filesystem::remove(output);
    const std::string command = std::string("\"") + SHAPES_GLSLANG_VALIDATOR + "\" " + arguments +
                                " \"" + input.string() + "\" -o \"" + output.string() + "\" > \"" +
                                (dir / "log.txt").string() + "\" 2>&1";
    const int status = std::system(command.c_str());
    EXPECT_EQ(status, 0) << command << "\n"
                         << [&] {
                                const auto log = read_file(dir / "log.txt");
                                return std::string(log.begin(), log.end());
                            }();
    std::vector<uint8_t> words = read_file(output);
    std::filesystem::remove_all(dir);
    return words;
}

} // namespace

TEST(Spirv, AgreesWithGlslangValidator) {
    struct Case {
        const char* source;
        spirv::Language lang;
        spirv::Stage stage;
        const char* file_name;
        const char* arguments;
    };
    const Case cases[] = {
        {kGlslVertex, spirv::Language::Glsl, spirv::Stage::Vertex, "patch.vert", "-V"},
        {kGlslFragment, spirv::Language::Glsl, spirv::Stage::Fragment, "patch.frag", "-V"},
        {kHlslVertex, spirv::Language::Hlsl, spirv::Stage::Vertex, "patch.hlsl",
         "-D -V -S vert -e main"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file_name);
        const spirv::Module module = spirv::compile(c.source, c.lang, c.stage);
        ASSERT_TRUE(module.ok) << module.log;
        const std::vector<uint8_t> tool = run_glslang_validator(c.arguments, c.file_name, c.source);
        ASSERT_FALSE(tool.empty());
        EXPECT_EQ(spirv::to_bytes(module.words), tool);
    }
}
