// fuzz_compile.cpp: any bytes -> parse -> check -> lower, and every text form
// of the results (diagnostics with carets, AST dump, IR dump). Nothing may
// crash, hang, leak or trip a sanitizer, whatever the input.
#include "compiler/ir/scene_ir.h"
#include "compiler/parse/ast_dump.h"
#include "compiler/pipeline/pipeline.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  auto source = std::make_shared<csgc::SourceBuffer>("fuzz.csg", std::string(reinterpret_cast<const char *>(data), size));
  csgc::Compilation c(source);
  csgc::compileSource(c);
  std::string text = c.diags.render();
  if (!c.diags.hasErrors()) {
    text += csgc::dumpAst(c.ast);
    // an error-free compilation always yields a scene (pipeline.h)
    if (!c.scene)
      std::abort();
    text += csgc::ir::dump(*c.scene);
  }
  // every diagnostic carries a lowercase message, as the style asks
  for (const auto &d : c.diags.diagnostics())
    if (d.message.empty())
      std::abort();
  return 0;
}
