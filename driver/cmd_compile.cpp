// cmd_compile.cpp: `csgc compile FILE -o scene.o`: the scene as an object
// file and a C header, for programs that link the ray-distance function.
#include "driver/commands.h"
#include "driver/common.h"
#include "driver/output_files.h"

#include "compiler/jit/jit.h"

#include <cctype>
#include <cstdio>

namespace csgc::driver {

Command addCompile(CLI::App &app) {
  auto *cmd = app.add_subcommand("compile", "Compile a scene to an object file and a C header");
  struct Args {
    std::string path, object, header, prefix = "scene", precision = "both", cpu = "native", target;
    bool fma = false;
    int optLevel = 3;
    CheckOptions check;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->path, "the .csg file")->required();
  cmd->add_option("-o,--output", a->object, "the object file to write")->required();
  cmd->add_option("--header", a->header, "the C header to write (default: the object's name with .h)");
  cmd->add_option("--prefix", a->prefix, "prefix of the exported names (default: scene)");
  cmd->add_option("--precision", a->precision, "f32, f64 or both (default)")
      ->check(CLI::IsMember({"f32", "f64", "both"}));
  cmd->add_option("--cpu", a->cpu, "native (default), generic, or an LLVM CPU name such as znver4");
  cmd->add_option("--target", a->target, "an LLVM target triple (default: the host's)");
  cmd->add_flag("--fma", a->fma, "allow FMA contraction");
  cmd->add_option("-O,--opt-level", a->optLevel,
                  "LLVM optimization level, 0..3 (default 3; lower levels compile faster, to slower code)")
      ->check(CLI::Range(0, 3));
  addFacetsOption(*cmd, a->check);
  return [a] {
    auto c = compileFile(a->path, StopAfter::Lower, a->check);
    if (!c || !c->scene)
      return 1;
    bool identifier = !a->prefix.empty() && !std::isdigit(static_cast<unsigned char>(a->prefix[0]));
    for (char ch : a->prefix)
      identifier = identifier && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
    if (!identifier) {
      std::fprintf(stderr, "csgc: error: --prefix '%s' is not a C identifier\n", a->prefix.c_str());
      return 2;
    }
    jit::ObjectOptions opt;
    opt.objectPath = a->object;
    opt.headerPath = a->header;
    if (opt.headerPath.empty()) {
      size_t dot = a->object.rfind('.');
      size_t slash = a->object.rfind('/');
      bool hasExt = dot != std::string::npos && (slash == std::string::npos || dot > slash);
      opt.headerPath = (hasExt ? a->object.substr(0, dot) : a->object) + ".h";
    }
    opt.prefix = a->prefix;
    opt.f32 = a->precision != "f64";
    opt.f64 = a->precision != "f32";
    opt.jit.cpu = a->cpu;
    opt.jit.triple = a->target;
    opt.jit.fma = a->fma;
    opt.jit.optLevel = a->optLevel;
    // Both files appear together, whole, or not at all.
    PendingOutputs outputs;
    std::string finalObject = opt.objectPath, finalHeader = opt.headerPath;
    opt.objectPath = outputs.add(finalObject);
    opt.headerPath = outputs.add(finalHeader);
    std::string error;
    if (!jit::writeObject(*c->scene, opt, &error) || !outputs.commit(&error)) {
      std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
      return 1;
    }
    return 0;
  };
}

} // namespace csgc::driver
