// In-process SPIR-V: glslang for GLSL/HLSL -> SPIR-V, SPIRV-Tools for
// validation, size optimisation and disassembly. The settings mirror
// glslangValidator's `-V` path step for step (StandAlone.cpp,
// CompileAndLinkShaderUnits): parse with Vulkan + SPIR-V rules, link a
// one-shader program, mapIO, then GlslangToSpv with the optimiser enabled,
// which glslang only runs for HLSL (its legalisation passes) unless asked to
// optimise for size.
//
// glslang's process state (keyword maps, built-in symbol tables, TLS slots) is
// set up once by InitializeProcess under std::call_once. It is never torn down:
// FinalizeProcess at exit could run while another thread, or a static
// destructor elsewhere, still compiles, and the OS reclaims the memory anyway.
// glslang counts InitializeProcess calls, so a component that pairs its own
// Initialize/Finalize cannot tear the state out from under us. Per-thread
// state is created by glslang itself on each thread's first parse.
#include "spirv.hpp"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <spirv-tools/libspirv.hpp>
#include <spirv-tools/optimizer.hpp>

#include <climits>
#include <cstdlib>
#include <mutex>

namespace shapes::spirv {
namespace {

// Vulkan 1.0 consumes SPIR-V 1.0; every tool here works under its rules.
constexpr spv_target_env kTargetEnv = SPV_ENV_VULKAN_1_0;

// glslangValidator's default GLSL version when the source has no #version
// (ES 100); our sources always carry `#version 450`, HLSL ignores it.
constexpr int kDefaultVersion = 100;

void initialise_glslang() {
    static std::once_flag once;
    std::call_once(once, [] { glslang::InitializeProcess(); });
}

EShLanguage glslang_stage(Stage stage) {
    switch (stage) {
    case Stage::Vertex:
        return EShLangVertex;
    case Stage::Fragment:
        return EShLangFragment;
    }
    std::abort(); // not a Stage
}

void append_line(std::string& log, std::string_view text) {
    if (text.empty()) return;
    log.append(text);
    if (log.back() != '\n') log.push_back('\n');
}

// SpvBuildLogger has no accessor for its errors; getAllMessages() prefixes
// each with "error: ".
bool has_error_line(const std::string& messages) {
    std::string_view rest = messages;
    while (!rest.empty()) {
        const size_t end = rest.find('\n');
        const std::string_view line = rest.substr(0, end);
        if (line.starts_with("error")) return true;
        if (end == std::string_view::npos) break;
        rest.remove_prefix(end + 1);
    }
    return false;
}

const char* level_name(spv_message_level_t level) {
    switch (level) {
    case SPV_MSG_FATAL:
        return "fatal";
    case SPV_MSG_INTERNAL_ERROR:
        return "internal error";
    case SPV_MSG_ERROR:
        return "error";
    case SPV_MSG_WARNING:
        return "warning";
    case SPV_MSG_INFO:
        return "info";
    case SPV_MSG_DEBUG:
        return "debug";
    }
    return "message";
}

// A SPIRV-Tools message consumer that appends `level: line N: message`, as
// spirv-val prints it. N is the instruction number for validation errors and
// the word offset for errors in the binary itself (header, bad word counts).
spvtools::MessageConsumer collect_into(std::string& log) {
    return [&log](spv_message_level_t level, const char*, const spv_position_t& position,
                  const char* message) {
        std::string line = level_name(level);
        line += ": line ";
        line += std::to_string(position.index);
        line += ": ";
        line += message;
        append_line(log, line);
    };
}

} // namespace

Module compile(std::string_view source, Language lang, Stage stage, const std::string& entry) {
    initialise_glslang();
    Module out;
    if (source.size() > static_cast<size_t>(INT_MAX)) {
        out.log = "error: shader source too large for glslang\n";
        return out;
    }

    const bool hlsl = lang == Language::Hlsl;
    const EShLanguage language = glslang_stage(stage);
    // As glslangValidator's SetMessageOptions for `-V` (and `-D`); HLSL
    // legalisation messages stay off because the optimiser is on.
    const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules |
                                                   (hlsl ? EShMsgReadHlsl : EShMsgDefault));

    // The program must be destroyed before the shader it links (it refers to
    // the shader's intermediate tree): declaration order guarantees it.
    glslang::TShader shader(language);
    const char* text = source.data();
    const int length = static_cast<int>(source.size());
    shader.setStringsWithLengths(&text, &length, 1);
    shader.setEntryPoint(entry.c_str());
    shader.setEnvInput(hlsl ? glslang::EShSourceHlsl : glslang::EShSourceGlsl, language,
                       glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);

    // Generated shaders are self-contained: #include is an error.
    glslang::TShader::ForbidIncluder includer;
    const bool parsed =
        shader.parse(GetDefaultResources(), kDefaultVersion, false, messages, includer);
    append_line(out.log, shader.getInfoLog());
    append_line(out.log, shader.getInfoDebugLog());
    if (!parsed) return out;

    glslang::TProgram program;
    program.addShader(&shader);
    const bool linked = program.link(messages) && program.mapIO();
    append_line(out.log, program.getInfoLog());
    append_line(out.log, program.getInfoDebugLog());
    const glslang::TIntermediate* intermediate = program.getIntermediate(language);
    if (!linked || intermediate == nullptr) return out;
    // For HLSL glslang only warns "Entry point not found" and emits an empty
    // main; that module is never what a backend meant, so it is an error here.
    if (intermediate->getNumEntryPoints() < 1) {
        append_line(out.log, "error: entry point '" + entry + "' not found");
        return out;
    }

    glslang::SpvOptions options;
    options.disableOptimizer = false; // as the tool without -Od: legalises HLSL
    spv::SpvBuildLogger logger;
    glslang::GlslangToSpv(*intermediate, out.words, &logger, &options);
    const std::string spv_messages = logger.getAllMessages();
    append_line(out.log, spv_messages);

    out.ok = !out.words.empty() && !has_error_line(spv_messages);
    if (!out.ok) out.words.clear();
    return out;
}

std::string validate(const std::vector<uint32_t>& words) {
    std::string log;
    spvtools::SpirvTools tools(kTargetEnv);
    tools.SetMessageConsumer(collect_into(log));
    if (tools.Validate(words)) return "";
    if (log.empty()) log = "error: invalid SPIR-V (no message from the validator)\n";
    return log;
}

Module optimize_size(const std::vector<uint32_t>& words) {
    Module out;
    spvtools::Optimizer optimizer(kTargetEnv);
    optimizer.SetMessageConsumer(collect_into(out.log));
    optimizer.RegisterSizePasses();
    // Run() validates its input before the passes (OptimizerOptions default).
    if (!optimizer.Run(words.data(), words.size(), &out.words)) {
        if (out.log.empty()) out.log = "error: spirv-opt -Os failed\n";
        out.words.clear();
        return out;
    }
    const std::string problems = validate(out.words);
    if (!problems.empty()) {
        append_line(out.log, "error: size-optimised module does not validate:");
        append_line(out.log, problems);
        out.words.clear();
        return out;
    }
    out.ok = true;
    return out;
}

std::string disassemble(const std::vector<uint32_t>& words) {
    std::string log;
    std::string text;
    spvtools::SpirvTools tools(kTargetEnv);
    tools.SetMessageConsumer(collect_into(log));
    const uint32_t options =
        SPV_BINARY_TO_TEXT_OPTION_INDENT | SPV_BINARY_TO_TEXT_OPTION_FRIENDLY_NAMES;
    if (tools.Disassemble(words, &text, options)) return text;
    if (log.empty()) log = "error: cannot disassemble\n";
    // Comment out every line so the result still reads as SPIR-V assembly.
    std::string commented;
    std::string_view rest = log;
    while (!rest.empty()) {
        const size_t end = rest.find('\n');
        commented += "; ";
        commented += rest.substr(0, end);
        commented += '\n';
        if (end == std::string_view::npos) break;
        rest.remove_prefix(end + 1);
    }
    return commented;
}

std::vector<uint8_t> to_bytes(const std::vector<uint32_t>& words) {
    std::vector<uint8_t> bytes;
    bytes.reserve(words.size() * 4);
    for (const uint32_t word : words) {
        for (int shift = 0; shift < 32; shift += 8) {
            bytes.push_back(static_cast<uint8_t>(word >> shift));
        }
    }
    return bytes;
}

} // namespace shapes::spirv
