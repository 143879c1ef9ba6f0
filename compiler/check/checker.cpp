// checker.cpp: nodes, argument binding and the checks of LANGUAGE.md.
#include "compiler/check/checker.h"

#include "compiler/check/builtins.h"
#include "compiler/check/colors.h"
#include "compiler/check/eval.h"
#include "compiler/check/polyhedron.h"
#include "compiler/check/value.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string_view>

namespace csgc::check {

namespace {

// A transform whose determinant is this small relative to the product of
// its row lengths is singular. The ratio is 1 for any rotation or (even
// extreme) axis scaling and reaches 0 only as rows become dependent, so it
// flags collapsed maps without flagging tiny or huge models.
constexpr Real kSingularTransformRatio = 1e-12L;

constexpr Affine kIdentity{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

struct ParamSpec {
  std::vector<std::string_view> positional; // in OpenSCAD's positional order
  std::vector<std::string_view> namedOnly;

  bool knows(std::string_view name) const {
    return std::find(positional.begin(), positional.end(), name) != positional.end() ||
           std::find(namedOnly.begin(), namedOnly.end(), name) != namedOnly.end();
  }
};

const std::map<std::string_view, ParamSpec> &nodeSpecs() {
  static const std::map<std::string_view, ParamSpec> specs = {
      {"cube", {{"size", "center"}, {}}},
      {"sphere", {{"r"}, {"d"}}},
      {"cylinder", {{"h", "r1", "r2", "center"}, {"r", "d", "d1", "d2"}}},
      {"polyhedron", {{"points", "faces", "convexity"}, {"triangles"}}},
      {"plane", {{"point", "normal"}, {}}},
      {"cone", {{"apex", "axis", "angle"}, {}}},
      {"infinite_cylinder", {{"point", "axis", "r"}, {}}},
      {"union", {{}, {}}},
      {"group", {{}, {}}},
      {"intersection", {{}, {}}},
      {"difference", {{}, {}}},
      {"render", {{"convexity"}, {}}},
      {"color", {{"c", "alpha"}, {}}},
      {"multmatrix", {{"m"}, {}}},
      {"translate", {{"v"}, {}}},
      {"rotate", {{"a", "v"}, {}}},
      {"scale", {{"v"}, {}}},
      {"mirror", {{"v"}, {}}},
  };
  return specs;
}

// OpenSCAD nodes this language does not model (2D, extrusions, hull, ...).
bool isForeignNode(std::string_view name) {
  static const std::set<std::string_view> names = {
      "square", "circle", "polygon", "text", "import", "surface", "projection", "offset",
      "linear_extrude", "rotate_extrude", "hull", "minkowski", "resize", "children", "echo",
      "assert", "roof", "fill", "for", "intersection_for", "if", "let", "each", "parent_module"};
  return names.count(name) > 0;
}

SourceRange nodeRange(const ast::Stmt &stmt) { return stmt.nameRange.valid() ? stmt.nameRange : stmt.range; }

// The evaluated arguments of one node, by parameter name. Undef arguments
// are left out: in OpenSCAD, passing undef is passing nothing.
struct Arguments {
  struct Bound {
    Value value;
    SourceRange range; // the whole argument
  };
  std::map<std::string, Bound, std::less<>> values;
  bool failed = false; // some argument did not evaluate or bind (already reported)
  std::optional<Real> fn, fa, fs;

  const Bound *find(std::string_view name) const {
    auto it = values.find(name);
    return it == values.end() ? nullptr : &it->second;
  }
  bool has(std::string_view name) const { return find(name) != nullptr; }
};

Affine multiply(const Affine &a, const Affine &b) {
  Affine r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      Real sum = j == 3 ? a[i][3] : 0;
      for (int k = 0; k < 3; ++k)
        sum += a[i][k] * b[k][j];
      r[i][j] = sum;
    }
  return r;
}

Affine axisRotation(int axis, Real degrees) {
  Real c = cosDegrees(degrees), s = sinDegrees(degrees);
  int i = (axis + 1) % 3, j = (axis + 2) % 3;
  Affine m = kIdentity;
  m[i][i] = c;
  m[i][j] = -s;
  m[j][i] = s;
  m[j][j] = c;
  return m;
}

// Rodrigues' formula for a turn of `degrees` about the unit axis u.
Affine axisAngleRotation(const Vec3 &u, Real degrees) {
  for (int axis = 0; axis < 3; ++axis) // exact for the coordinate axes
    if (std::fabs(u[axis]) == 1)
      return axisRotation(axis, u[axis] > 0 ? degrees : -degrees);
  Real c = cosDegrees(degrees), s = sinDegrees(degrees), t = 1 - c;
  Affine m = kIdentity;
  m[0][0] = c + t * u[0] * u[0];
  m[0][1] = t * u[0] * u[1] - s * u[2];
  m[0][2] = t * u[0] * u[2] + s * u[1];
  m[1][0] = t * u[1] * u[0] + s * u[2];
  m[1][1] = c + t * u[1] * u[1];
  m[1][2] = t * u[1] * u[2] - s * u[0];
  m[2][0] = t * u[2] * u[0] - s * u[1];
  m[2][1] = t * u[2] * u[1] + s * u[0];
  m[2][2] = c + t * u[2] * u[2];
  return m;
}

Real norm(const Vec3 &v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void propagateColor(Solid &s, const Solid *inherited) {
  if (s.hasColor)
    inherited = &s; // the nearest enclosing color() wins
  else if (inherited) {
    s.hasColor = true;
    s.color = inherited->color;
  }
  for (auto &child : s.children)
    propagateColor(*child, inherited);
}

class Checker {
public:
  // consume: the AST is the caller's to give up (checkFile's rvalue form),
  // and each node statement is freed once built (see consumed()).
  Checker(DiagnosticSink &diags, const CheckOptions &options, bool consume)
      : diags_(diags), eval_(diags), options_(options), consume_(consume) {}

  CheckedScene run(const ast::File &file) {
    Scope top;
    top.define(file.statements);
    Block block = buildBlock(file.statements, top);
    CheckedScene scene;
    scene.source = file.source;
    scene.root = std::make_unique<Solid>();
    scene.root->kind = SolidKind::Union;
    scene.root->nodeName = "group";
    if (rootClaimed_) {
      if (rootOverride_)
        scene.root->children.push_back(std::move(rootOverride_));
    } else {
      scene.root->children = std::move(block.solids);
    }
    propagateColor(*scene.root, nullptr);
    return scene;
  }

private:
  struct Block {
    std::vector<SolidPtr> solids;
    int nodes = 0;   // node statements that take part in the solid
    int removed = 0; // node statements dropped by '*', '%' or taken by '!'
  };

  // --- statements -------------------------------------------------------

  Block buildBlock(const std::vector<ast::StmtPtr> &statements, const Scope &scope) {
    Block block;
    for (const auto &stmt : statements) {
      if (stmt->kind != ast::StmtKind::Node)
        continue;
      switch (stmt->modifier) {
      case ast::Modifier::Disable: // OpenSCAD does not even evaluate it
        ++block.removed;
        continue;
      case ast::Modifier::Background: // checked, but not part of the solid
        ++block.removed;
        buildNode(*stmt, scope);
        consumed(stmt);
        continue;
      case ast::Modifier::Root:
        if (!rootClaimed_) {
          // claimed before the children are built, so the outermost '!' wins
          rootClaimed_ = true;
          ++block.removed;
          rootOverride_ = buildNode(*stmt, scope);
          consumed(stmt);
          continue;
        }
        diags_.warning(nodeRange(*stmt), "root modifier '!' is used more than once; only the first is used");
        break;
      case ast::Modifier::Highlight:
      case ast::Modifier::None:
        break;
      }
      ++block.nodes;
      if (SolidPtr s = buildNode(*stmt, scope))
        block.solids.push_back(std::move(s));
      consumed(stmt);
    }
    return block;
  }

  // A node statement just built: freed when the AST is ours to consume, so
  // that the solids built next reuse its memory (a large scene's AST and
  // solids are the front end's peak) instead of touching fresh pages. Only
  // node statements: a scope keeps pointers to the assignments, and nothing
  // keeps one to a node statement once built. (The const_cast is sound:
  // checkFile(ast::File &&) owns the tree.)
  void consumed(const ast::StmtPtr &stmt) {
    if (consume_)
      const_cast<ast::StmtPtr &>(stmt).reset();
  }

  Block buildChildren(const ast::Stmt &stmt, const Scope &scope) {
    if (!stmt.hasBlock)
      return buildBlock(stmt.children, scope);
    Scope inner(&scope); // assignments in { } are local to it
    inner.define(stmt.children);
    return buildBlock(stmt.children, inner);
  }

  SolidPtr buildNode(const ast::Stmt &stmt, const Scope &scope) {
    const std::string &name = stmt.name;
    if (name == "torus") {
      diags_.error(nodeRange(stmt), "torus is not convex and is not in the language; every leaf must be convex");
      return nullptr;
    }
    if (isForeignNode(name)) {
      diags_.error(nodeRange(stmt), "'" + name +
                                        "' is not a 3D solid this language models (it models cube, sphere, "
                                        "cylinder, polyhedron, plane, cone, infinite_cylinder and their "
                                        "booleans and transforms)");
      return nullptr;
    }
    auto spec = nodeSpecs().find(name);
    if (spec == nodeSpecs().end()) {
      diags_.error(nodeRange(stmt), "unknown node '" + name + "'");
      return nullptr;
    }

    auto solid = std::make_unique<Solid>();
    solid->range = nodeRange(stmt);
    solid->nodeName = name;
    Arguments args = bind(stmt, scope, spec->second);
    applyFacets(*solid, args, stmt, scope);

    bool ok;
    if (name == "union" || name == "group" || name == "render" || name == "intersection" ||
        name == "difference" || name == "color")
      ok = buildBoolean(*solid, stmt, args, scope);
    else if (name == "multmatrix" || name == "translate" || name == "rotate" || name == "scale" ||
             name == "mirror")
      ok = buildTransform(*solid, stmt, args, scope);
    else if (++leafCount_ > kMaxLeaves) {
      if (leafCount_ == kMaxLeaves + 1)
        diags_.error(nodeRange(stmt), "scene has too many leaves (limit " + std::to_string(kMaxLeaves) + ")");
      return nullptr;
    } else
      ok = buildLeaf(*solid, stmt, args);
    if (!ok || args.failed)
      return nullptr;
    return solid;
  }

  // Binds positional and named arguments to the node's parameters.
  Arguments bind(const ast::Stmt &stmt, const Scope &scope, const ParamSpec &spec) {
    Arguments args;
    size_t nextPositional = 0;
    std::set<std::string> seen;
    for (const ast::Arg &arg : stmt.args) {
      if (!arg.name.empty() && arg.name[0] == '$') { // $fn, $fa, $fs, $t: accepted, kept, not used
        std::optional<Value> v = arg.value ? eval_.eval(*arg.value, scope) : std::nullopt;
        if (v && v->isNumber()) {
          if (arg.name == "$fn") args.fn = v->number;
          if (arg.name == "$fa") args.fa = v->number;
          if (arg.name == "$fs") args.fs = v->number;
        }
        continue;
      }
      std::string name = arg.name;
      if (name.empty()) {
        if (nextPositional >= spec.positional.size()) {
          diags_.error(arg.range, spec.positional.empty()
                                      ? stmt.name + " takes no arguments"
                                      : stmt.name + " takes at most " + std::to_string(spec.positional.size()) +
                                            " positional arguments, got " +
                                            std::to_string(countPositional(stmt)));
          args.failed = true;
          continue;
        }
        name = spec.positional[nextPositional++];
      } else if (!spec.knows(name)) {
        diags_.error(arg.range, "unknown argument '" + name + "' for " + stmt.name);
        args.failed = true;
        continue;
      }
      if (!seen.insert(name).second) {
        diags_.error(arg.range, "duplicate argument '" + name + "' for " + stmt.name);
        args.failed = true;
        continue;
      }
      std::optional<Value> v = arg.value ? eval_.eval(*arg.value, scope) : std::nullopt;
      if (!v) {
        args.failed = true;
        continue;
      }
      if (v->isUndef())
        continue;
      args.values[name] = Arguments::Bound{std::move(*v), arg.range};
    }
    return args;
  }

  static size_t countPositional(const ast::Stmt &stmt) {
    return std::count_if(stmt.args.begin(), stmt.args.end(), [](const ast::Arg &a) { return a.name.empty(); });
  }

  void applyFacets(Solid &solid, const Arguments &args, const ast::Stmt &stmt, const Scope &scope) {
    auto setting = [&](const std::optional<Real> &given, const char *name, Real &out) {
      if (given) {
        out = *given;
        return;
      }
      std::optional<Value> v = eval_.lookupIfDefined(name, nodeRange(stmt), scope);
      if (v && v->isNumber())
        out = v->number;
    };
    setting(args.fn, "$fn", solid.fn);
    setting(args.fa, "$fa", solid.fa);
    setting(args.fs, "$fs", solid.fs);
  }

  // --- typed arguments --------------------------------------------------
  // Each leaves `out` as it is when the argument is absent and returns false
  // after reporting a type error.

  bool getNumber(const Arguments &args, std::string_view name, Real &out) {
    const Arguments::Bound *b = args.find(name);
    if (!b)
      return true;
    if (!b->value.isNumber()) {
      diags_.error(b->range, "expected a number for '" + std::string(name) + "', got " + describe(b->value));
      return false;
    }
    out = b->value.number;
    return true;
  }

  bool getBool(const Arguments &args, std::string_view name, bool &out) {
    const Arguments::Bound *b = args.find(name);
    if (!b)
      return true;
    if (b->value.kind != Value::Kind::Bool) {
      diags_.error(b->range, "expected true or false for '" + std::string(name) + "', got " + describe(b->value));
      return false;
    }
    out = b->value.boolean;
    return true;
  }

  // A 3-vector; with `allow2`, a 2-vector gets `fill` as its z.
  bool getVec3(const Arguments &args, std::string_view name, Vec3 &out, bool allow2 = false, Real fill = 0) {
    const Arguments::Bound *b = args.find(name);
    if (!b)
      return true;
    const Value &v = b->value;
    if (v.isNumberVector(3) || (allow2 && v.isNumberVector(2))) {
      out = {v.items[0].number, v.items[1].number, v.items.size() == 3 ? v.items[2].number : fill};
      return true;
    }
    diags_.error(b->range, std::string("expected a vector of ") + (allow2 ? "2 or 3" : "3") + " numbers for '" +
                               std::string(name) + "', got " + describeForVector(v));
    return false;
  }

  bool requireArg(const Arguments &args, const ast::Stmt &stmt, std::string_view name) {
    if (args.has(name))
      return true;
    // an argument that failed to evaluate was reported already
    if (!args.failed)
      diags_.error(nodeRange(stmt), "missing required argument '" + std::string(name) + "' for " + stmt.name);
    return false;
  }

  SourceRange rangeOf(const Arguments &args, std::string_view name, const ast::Stmt &stmt) {
    const Arguments::Bound *b = args.find(name);
    return b ? b->range : nodeRange(stmt);
  }

  bool nonZeroAxis(const Arguments &args, const ast::Stmt &stmt, std::string_view name, const Vec3 &v) {
    if (norm(v) > 0)
      return true;
    diags_.error(rangeOf(args, name, stmt),
                 stmt.name + " " + std::string(name) + " must not be the zero vector");
    return false;
  }

  // --- leaves -----------------------------------------------------------

  bool buildLeaf(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    bool hasChildren = std::any_of(stmt.children.begin(), stmt.children.end(),
                                   [](const ast::StmtPtr &c) { return c->kind == ast::StmtKind::Node; });
    if (hasChildren)
      diags_.warning(nodeRange(stmt), stmt.name + " takes no children; they are ignored");
    const std::string &name = stmt.name;
    if (name == "cube") return buildCube(s, stmt, args);
    if (name == "sphere") return buildSphere(s, stmt, args);
    if (name == "cylinder") return buildCylinder(s, stmt, args);
    if (name == "polyhedron") return buildPolyhedron(s, stmt, args);
    if (name == "plane") return buildPlane(s, stmt, args);
    if (name == "cone") return buildCone(s, stmt, args);
    if (name == "infinite_cylinder") return buildInfiniteCylinder(s, stmt, args);
    diags_.error(nodeRange(stmt), "internal compiler error: no checker for node '" + name + "'");
    return false;
  }

  bool buildCube(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Cube;
    bool ok = getBool(args, "center", s.center);
    if (const Arguments::Bound *b = args.find("size")) {
      const Value &v = b->value;
      if (v.isNumber()) {
        s.size = {v.number, v.number, v.number};
      } else if (v.isNumberVector(3)) {
        s.size = {v.items[0].number, v.items[1].number, v.items[2].number};
      } else {
        diags_.error(b->range, v.isNumberVector() ? "expected a vector of 3 numbers for 'size', got " +
                                                        describeForVector(v)
                                                  : "expected a number or a vector of 3 numbers for 'size', got " +
                                                        describe(v));
        return false;
      }
      if (s.size[0] <= 0 || s.size[1] <= 0 || s.size[2] <= 0) {
        diags_.error(b->range, "cube size must be positive, got " + formatValue(v));
        return false;
      }
    }
    return ok;
  }

  bool buildSphere(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Sphere;
    if (args.has("d")) { // d beats r, as in OpenSCAD
      Real d = 2;
      if (!getNumber(args, "d", d))
        return false;
      if (d <= 0) {
        diags_.error(rangeOf(args, "d", stmt), "sphere diameter must be positive, got " + formatNumber(d));
        return false;
      }
      s.r = d / 2;
      return true;
    }
    if (!getNumber(args, "r", s.r))
      return false;
    if (s.r <= 0) {
      diags_.error(rangeOf(args, "r", stmt), "sphere radius must be positive, got " + formatNumber(s.r));
      return false;
    }
    return true;
  }

  bool buildCylinder(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Cylinder;
    bool ok = getBool(args, "center", s.center) && getNumber(args, "h", s.h);
    if (ok && s.h <= 0) {
      diags_.error(rangeOf(args, "h", stmt), "cylinder height must be positive, got " + formatNumber(s.h));
      ok = false;
    }
    // Which argument gave each end's radius: d beats r, r1/d1 and r2/d2 beat both.
    struct Radius {
      Real value = 1;
      std::string_view arg; // empty: the default
    };
    auto pick = [&](std::string_view diameter, std::string_view radius, Radius &out) {
      Real x = 0;
      if (args.has(diameter)) {
        if (!getNumber(args, diameter, x))
          return false;
        out = {x / 2, diameter};
      } else if (args.has(radius)) {
        if (!getNumber(args, radius, x))
          return false;
        out = {x, radius};
      }
      return true;
    };
    Radius both, bottom, top;
    if (!pick("d", "r", both))
      return false;
    bottom = top = both;
    if (!pick("d1", "r1", bottom) || !pick("d2", "r2", top))
      return false;
    auto negative = [&](const Radius &r) {
      std::string what = r.arg[0] == 'd' ? "diameter" : "radius";
      if (r.arg.size() > 1)
        what += " " + std::string(r.arg);
      Real given = r.arg[0] == 'd' ? r.value * 2 : r.value;
      diags_.error(rangeOf(args, r.arg, stmt), "cylinder " + what + " must not be negative, got " + formatNumber(given));
      ok = false;
    };
    if (bottom.value < 0)
      negative(bottom);
    if (top.value < 0 && top.arg != bottom.arg)
      negative(top);
    if (bottom.value == 0 && top.value == 0) {
      SourceRange at = bottom.arg == top.arg ? rangeOf(args, bottom.arg, stmt) : nodeRange(stmt);
      diags_.error(at, "cylinder radii are both 0, which is not a solid");
      ok = false;
    }
    s.r1 = bottom.value;
    s.r2 = top.value;
    return ok;
  }

  bool buildPolyhedron(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Polyhedron;
    if (args.has("faces") && args.has("triangles")) {
      diags_.error(rangeOf(args, "triangles", stmt),
                   "polyhedron takes 'faces' or its old name 'triangles', not both");
      return false;
    }
    std::string_view facesName = args.has("triangles") ? "triangles" : "faces";
    bool ok = requireArg(args, stmt, "points");
    if (!args.has(facesName))
      ok = requireArg(args, stmt, "faces") && ok;
    if (!ok)
      return false;
    std::optional<CheckedPolyhedron> p =
        checkPolyhedron(args.find("points")->value, args.find(facesName)->value, facesName, diags_);
    if (!p)
      return false;
    s.points = std::move(p->points);
    s.faces = std::move(p->faces);
    return true;
  }

  bool buildPlane(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Plane;
    s.normal = {0, 0, 1};
    bool ok = getVec3(args, "point", s.point);
    if (!getVec3(args, "normal", s.normal))
      return false;
    return nonZeroAxis(args, stmt, "normal", s.normal) && ok;
  }

  bool buildCone(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::Cone;
    bool ok = getVec3(args, "apex", s.point);
    if (getVec3(args, "axis", s.normal))
      ok = nonZeroAxis(args, stmt, "axis", s.normal) && ok;
    else
      ok = false;
    if (!requireArg(args, stmt, "angle") || !getNumber(args, "angle", s.angleDeg))
      return false;
    SourceRange at = rangeOf(args, "angle", stmt);
    if (s.angleDeg == 90) {
      diags_.error(at, "cone angle 90 is a half-space, not a cone; use plane(point, normal) instead");
      return false;
    }
    if (s.angleDeg <= 0 || s.angleDeg >= 90) {
      diags_.error(at, "cone angle must be between 0 and 90 degrees, got " + formatNumber(s.angleDeg));
      return false;
    }
    return ok;
  }

  bool buildInfiniteCylinder(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    s.kind = SolidKind::InfiniteCylinder;
    bool ok = getVec3(args, "point", s.point);
    if (getVec3(args, "axis", s.normal))
      ok = nonZeroAxis(args, stmt, "axis", s.normal) && ok;
    else
      ok = false;
    if (!requireArg(args, stmt, "r") || !getNumber(args, "r", s.r))
      return false;
    if (s.r <= 0) {
      diags_.error(rangeOf(args, "r", stmt), "infinite_cylinder radius must be positive, got " + formatNumber(s.r));
      return false;
    }
    return ok;
  }

  // --- booleans and colour ----------------------------------------------

  bool buildBoolean(Solid &s, const ast::Stmt &stmt, const Arguments &args, const Scope &scope) {
    const std::string &name = stmt.name;
    s.kind = name == "intersection" ? SolidKind::Intersection
             : name == "difference" ? SolidKind::Difference
                                    : SolidKind::Union;
    bool ok = name != "color" || readColor(s, stmt, args);
    Block block = buildChildren(stmt, scope);
    if ((name == "group" || name == "union") && block.nodes == 0 && block.removed == 0)
      diags_.warning(nodeRange(stmt), "empty " + name + " is an empty solid");
    if (name == "difference" && block.nodes <= 1 && block.removed == 0)
      diags_.warning(nodeRange(stmt), "difference has no subtracted children");
    s.children = std::move(block.solids);
    return ok;
  }

  bool readColor(Solid &s, const ast::Stmt &stmt, const Arguments &args) {
    const Arguments::Bound *c = args.find("c");
    Real alpha = 1;
    bool ok = getNumber(args, "alpha", alpha);
    if (!c)
      return ok; // color() without a colour: a plain group
    const Value &v = c->value;
    Rgba rgba;
    if (v.kind == Value::Kind::String) {
      std::optional<Rgba> named = lookupColor(v.string);
      if (!named) {
        diags_.error(c->range, (!v.string.empty() && v.string[0] == '#' ? "invalid hex color '" : "unknown color name '") +
                                   v.string + "'");
        return false;
      }
      rgba = *named;
    } else if (v.isNumberVector(3) || v.isNumberVector(4)) {
      auto channel = [&](size_t i) { return static_cast<float>(std::clamp(v.items[i].number, Real(0), Real(1))); };
      rgba = {channel(0), channel(1), channel(2), v.items.size() == 4 ? channel(3) : 1.0f};
    } else {
      diags_.error(c->range, "expected a color name or a vector of 3 or 4 numbers for 'c', got " + describe(v));
      return false;
    }
    if (args.has("alpha"))
      rgba.a = static_cast<float>(std::clamp(alpha, Real(0), Real(1)));
    s.hasColor = true;
    s.color = rgba;
    return ok;
  }

  // --- transforms -------------------------------------------------------

  bool buildTransform(Solid &s, const ast::Stmt &stmt, const Arguments &args, const Scope &scope) {
    s.kind = SolidKind::Transform;
    bool ok = transformMatrix(stmt, args, s.matrix);
    Block block = buildChildren(stmt, scope);
    s.children = std::move(block.solids);
    return ok;
  }

  bool transformMatrix(const ast::Stmt &stmt, const Arguments &args, Affine &m) {
    const std::string &name = stmt.name;
    m = kIdentity;
    std::string_view argName = name == "multmatrix" ? "m" : name == "rotate" ? "a" : "v";
    if (name == "translate") {
      Vec3 v{0, 0, 0};
      if (!getVec3(args, "v", v, true, 0))
        return false;
      for (int i = 0; i < 3; ++i)
        m[i][3] = v[i];
    } else if (name == "scale") {
      Vec3 v{1, 1, 1};
      const Arguments::Bound *b = args.find("v");
      if (b && b->value.isNumber())
        v = {b->value.number, b->value.number, b->value.number};
      else if (!getVec3(args, "v", v, true, 1))
        return false;
      for (int i = 0; i < 3; ++i)
        m[i][i] = v[i];
    } else if (name == "mirror") {
      Vec3 n{1, 0, 0};
      if (!getVec3(args, "v", n, true, 0))
        return false;
      Real len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
      if (len2 == 0) {
        diags_.warning(rangeOf(args, "v", stmt), "mirror with a zero normal vector is the identity");
        return true;
      }
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          m[i][j] = (i == j ? 1 : 0) - 2 * n[i] * n[j] / len2;
    } else if (name == "rotate") {
      if (!rotationMatrix(stmt, args, m))
        return false;
    } else if (name == "multmatrix") {
      if (!multmatrix(args, m))
        return false;
    }
    return checkAffine(m, rangeOf(args, argName, stmt));
  }

  bool rotationMatrix(const ast::Stmt &stmt, const Arguments &args, Affine &m) {
    const Arguments::Bound *a = args.find("a");
    if (!a)
      return true; // rotate() is the identity
    if (a->value.isNumber()) {
      if (!args.has("v")) { // a scalar turns about z
        m = axisRotation(2, a->value.number);
        return true;
      }
      Vec3 v{0, 0, 1};
      if (!getVec3(args, "v", v))
        return false;
      Real len = norm(v);
      if (len == 0) {
        diags_.warning(rangeOf(args, "v", stmt), "rotate about a zero axis vector is the identity");
        return true;
      }
      m = axisAngleRotation({v[0] / len, v[1] / len, v[2] / len}, a->value.number);
      return true;
    }
    const Value &v = a->value;
    if (v.isNumberVector() && !v.items.empty() && v.items.size() <= 3) {
      // degrees about x, then y, then z: Rz * Ry * Rx
      for (size_t axis = 0; axis < v.items.size(); ++axis)
        m = multiply(axisRotation(static_cast<int>(axis), v.items[axis].number), m);
      return true;
    }
    diags_.error(a->range, "expected a number or a vector of 3 numbers for 'a', got " + describeForVector(v));
    return false;
  }

  bool multmatrix(const Arguments &args, Affine &m) {
    const Arguments::Bound *b = args.find("m");
    if (!b)
      return true;
    const Value &v = b->value;
    bool shaped = v.isVector() && (v.items.size() == 3 || v.items.size() == 4) &&
                  std::all_of(v.items.begin(), v.items.end(), [](const Value &row) { return row.isNumberVector(4); });
    if (!shaped) {
      diags_.error(b->range, "expected a 4x4 or 3x4 matrix for 'm', got " + describe(v));
      return false;
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        m[i][j] = v.items[i].items[j].number;
    if (v.items.size() == 4) {
      const auto &last = v.items[3].items;
      if (last[0].number != 0 || last[1].number != 0 || last[2].number != 0) {
        diags_.error(b->range, "multmatrix is not affine (last row must be [0, 0, 0, w])");
        return false;
      }
      Real w = last[3].number;
      if (w == 0) {
        diags_.error(b->range, "transform is singular");
        return false;
      }
      for (auto &row : m)
        for (Real &x : row)
          x /= w;
    }
    return true;
  }

  bool checkAffine(const Affine &m, SourceRange at) {
    for (const auto &row : m)
      for (Real x : row)
        if (!std::isfinite(x)) {
          diags_.error(at, "transform is not finite");
          return false;
        }
    Real det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Real rows = 1;
    for (int i = 0; i < 3; ++i)
      rows *= std::sqrt(m[i][0] * m[i][0] + m[i][1] * m[i][1] + m[i][2] * m[i][2]);
    if (rows == 0 || !(std::fabs(det) > kSingularTransformRatio * rows)) {
      diags_.error(at, "transform is singular");
      return false;
    }
    return true;
  }

  DiagnosticSink &diags_;
  Evaluator eval_;
  const CheckOptions &options_;
  bool rootClaimed_ = false;
  SolidPtr rootOverride_;
  size_t leafCount_ = 0; // leaves built so far, against kMaxLeaves
  bool consume_;
};

} // namespace

} // namespace csgc::check

namespace csgc {

check::CheckedScene checkFile(const ast::File &file, DiagnosticSink &diags, const CheckOptions &options) {
  check::Checker checker(diags, options, false);
  return checker.run(file);
}

check::CheckedScene checkFile(ast::File &&file, DiagnosticSink &diags, const CheckOptions &options) {
  ast::File owned = std::move(file); // its node statements freed as they are built, the rest on return
  check::Checker checker(diags, options, true);
  return checker.run(owned);
}

} // namespace csgc
