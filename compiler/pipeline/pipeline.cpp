// pipeline.cpp: reading sources and running the passes in order.
#include "compiler/pipeline/pipeline.h"

#include "compiler/lower/facets.h"
#include "compiler/lower/lower.h"
#include "compiler/parse/parser.h"

#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace csgc {

SourcePtr readSourceFile(const std::string &path, std::string *error) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    *error = "cannot open '" + path + "': no such file";
    return nullptr;
  }
  if (S_ISDIR(st.st_mode)) {
    *error = "cannot read '" + path + "': it is a directory";
    return nullptr;
  }
  if (static_cast<size_t>(st.st_size) > kMaxSourceBytes) {
    *error = "'" + path + "' is too large (limit 64 MiB)";
    return nullptr;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open '" + path + "'";
    return nullptr;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    *error = "cannot read '" + path + "'";
    return nullptr;
  }
  return std::make_shared<SourceBuffer>(path, text.str());
}

void compileSource(Compilation &c, StopAfter stop, const CheckOptions &options, Keep keep) {
  c.ast = parse(c.source, c.diags);
  if (c.diags.hasErrors() || stop == StopAfter::Parse)
    return;
  // Keeping the scene only, each tree is consumed by the pass that reads it:
  // its parts freed as they are done with, so the next tree reuses their
  // memory.
  const bool consume = keep == Keep::SceneOnly && stop == StopAfter::Lower;
  c.checked = consume ? checkFile(std::move(c.ast), c.diags, options) : checkFile(c.ast, c.diags, options);
  if (c.diags.hasErrors() || stop == StopAfter::Check)
    return;
  if (options.openscadFacets) {
    facets::checkFacets(c.checked, c.diags);
    if (c.diags.hasErrors())
      return;
  }
  const LowerOptions lower{options.openscadFacets};
  c.scene = std::make_shared<ir::Scene>(consume ? lowerScene(std::move(c.checked), lower) : lowerScene(c.checked, lower));
}

} // namespace csgc
