// exports.h: running OpenSCAD on its own examples, at test time, cached.
//
// Every example .scad is exported to .csg (the CSG tree csgc reads), and
// every pure-3D one also to STL (the mesh CGAL renders). Both land in a
// cache folder in the build tree and are redone only when the .scad is newer
// than the export, so reruns cost nothing.
//
// The STL is rendered from the exported .csg, not from the .scad: OpenSCAD
// prints multmatrix entries with 6 significant digits, and those rounded
// numbers are the model csgc sees; meshing the .scad would put the rotations
// of example024 (entries like 0.816497) about 1e-6 of the size apart from
// csgc for reasons that are not csgc's. Every `$fn = N` in the tree is
// replaced with one `$fn` for the whole model (the .csg spells $fn on each
// node, so `-D '$fn=...'` would not reach them), which makes every curved
// leaf a regular n-gon tessellation whose error bound follows from n alone.
#pragma once

#include <string>
#include <vector>

namespace csgc::openscad {

// A node in an export that the language does not model, as found by
// scanning the export text (not by csgc).
struct UnsupportedNode {
  std::string name; // empty: none
  unsigned line = 0, col = 0;
};

struct Example {
  std::string name;    // "example001"
  std::string scad;    // absolute path of the source
  std::string csg;     // the CSG export
  std::string meshCsg; // the export with every $fn replaced (pure-3D only)
  std::string stl;     // the mesh (pure-3D only); may not exist for an empty model
  bool pure3d = false;
  UnsupportedNode firstUnsupported;
  double csgExportSeconds = -1;  // -1: taken from the cache
  double stlRenderSeconds = -1;  // OpenSCAD's CGAL render; cached alongside the STL
  bool emptyModel = false;       // OpenSCAD rendered nothing (no STL written)
};

// The openscad executable: $CSGC_OPENSCAD, else the first `openscad` on
// PATH; empty when there is none.
std::string findOpenscad();

// Every *.scad under dir/*/ (one level of category folders, as shipped),
// sorted by path.
std::vector<std::string> listExamples(const std::string &examplesDir);

// The node names the language models (LANGUAGE.md, "Solids").
bool isModeledNode(const std::string &name);
// Scans an export for its first node (an identifier followed by '(' at
// statement level, outside strings and argument lists) that is not modeled.
UnsupportedNode firstUnsupportedNode(const std::string &text);

// Replaces the number after every `$fn =` with fn.
std::string withFragments(const std::string &csgText, int fn);

struct ExportOptions {
  std::string openscad;
  std::string cacheDir;
  int fn = 200;
};

// Exports one example (csg always, stl when pure-3D), reusing cached files
// that are newer than the .scad. False and *error on failure.
bool exportExample(const ExportOptions &opt, const std::string &scad, Example &out,
                   std::string *error);

// Runs argv (argv[0] looked up on PATH), stdout and stderr into logPath;
// returns the exit status (-1 when it could not start) and its wall time.
int runProgram(const std::vector<std::string> &argv, const std::string &logPath,
               double *seconds);

bool readFile(const std::string &path, std::string &out);

} // namespace csgc::openscad
