// tables.cpp: the data of a union emitted as tables (tables.h), rounded to
// T as the interpreter rounds it (boxes outward, parameters to nearest).
#include "compiler/jit/tables.h"

#include <algorithm>
#include <cmath>

namespace csgc::jit {

int tableKind(const ir::Scene &scene, int index) {
  const ir::Node &n = scene.nodes[index];
  if (n.kind != ir::NodeKind::Union || n.bvh.empty() || n.children.size() < kTableMinItems)
    return -1;
  bool spheres = true, polys = true, mixed = true;
  int lo = scene.partCount(), hi = 0;
  size_t parts = 0;
  for (int c : n.children) {
    const ir::Node &child = scene.nodes[c];
    if (child.kind != ir::NodeKind::Leaf)
      return -1;
    const ir::Leaf &leaf = scene.leaves[child.leaf];
    if (leaf.parts.empty())
      return -1;
    spheres = spheres && !leaf.mapped; // (a mapped leaf only in a mixed table)
    polys = polys && !leaf.mapped;
    spheres = spheres && leaf.parts.size() == 1 && leaf.parts[0].kind == ir::PartKind::Sphere;
    auto halfSpace = [](const ir::Part &p) { return p.kind == ir::PartKind::HalfSpace; };
    polys = polys && std::all_of(leaf.parts.begin(), leaf.parts.end(), halfSpace);
    // A mixed table's child: bounded, half-spaces after its first part
    // (a ball alone; a cylinder or cone first, as cylinder() lowers).
    const ir::PartKind first = leaf.parts[0].kind;
    mixed = mixed && !leaf.unbounded && std::all_of(leaf.parts.begin() + 1, leaf.parts.end(), halfSpace) &&
            (first != ir::PartKind::Sphere || leaf.parts.size() == 1);
    lo = std::min(lo, leaf.firstPart);
    hi = std::max(hi, leaf.firstPart + static_cast<int>(leaf.parts.size()));
    parts += leaf.parts.size();
  }
  // The part table is indexed by part - firstPart: the children's parts
  // must be one run (they are, for children written one after another).
  if (static_cast<size_t>(hi - lo) != parts)
    return -1;
  if (spheres)
    return kernels::kTableSpheres;
  if (polys)
    return kernels::kTablePolys;
  return mixed && n.children.size() >= kMixedTableMinItems ? kernels::kTableMixed : -1;
}

size_t unrolledLeaves(const ir::Scene &scene) {
  size_t tabled = 0; // (the packets unroll smaller tables: count those too)
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    if (scene.nodes[i].children.size() >= kPacketTableMinItems && tableKind(scene, static_cast<int>(i)) >= 0)
      tabled += scene.nodes[i].children.size();
  return scene.leaves.size() - tabled;
}

template <class T> TableData<T> buildTable(const ir::Scene &scene, int index) {
  const ir::Node &n = scene.nodes[index];
  TableData<T> t;
  t.kind = tableKind(scene, index);
  t.firstPart = scene.partCount();
  for (int c : n.children)
    t.firstPart = std::min(t.firstPart, scene.leaves[scene.nodes[c].leaf].firstPart);
  // Parts, for the normals and the half-space children.
  size_t partCount = 0;
  for (int c : n.children)
    partCount += scene.leaves[scene.nodes[c].leaf].parts.size();
  t.parts.resize(partCount);
  if (t.kind == kernels::kTableMixed) // (half-spaces' entries stay kPartHalfSpace; -1: no frame)
    t.axes.assign(partCount, kernels::TableAxis<T>{{0, 0, 0}, 0, kernels::kPartHalfSpace, -1});
  for (int c : n.children) {
    const ir::Leaf &leaf = scene.leaves[scene.nodes[c].leaf];
    if (leaf.mapped) { // its frame, as the interpreter's LeafT rounds it, named by each of its parts
      kernels::TableMap<T> f;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j)
          f.m[i][j] = static_cast<T>(leaf.leafFromWorld[i][j]);
      for (size_t i = 0; i < leaf.parts.size(); ++i)
        t.axes[leaf.firstPart + i - t.firstPart].map = static_cast<int32_t>(t.maps.size());
      t.maps.push_back(f);
    }
    for (size_t i = 0; i < leaf.parts.size(); ++i) {
      const ir::Part &p = leaf.parts[i];
      kernels::TablePart<T> &q = t.parts[leaf.firstPart + i - t.firstPart];
      for (int k = 0; k < 3; ++k)
        q.a[k] = static_cast<T>(p.a[k]);
      q.s = static_cast<T>(p.s);
      q.leaf = leaf.id;
      if (t.kind == kernels::kTableMixed && p.kind != ir::PartKind::HalfSpace) { // as the interpreter's PartT
        kernels::TableAxis<T> &x = t.axes[leaf.firstPart + i - t.firstPart];
        for (int k = 0; k < 3; ++k)
          x.b[k] = static_cast<T>(p.b[k]);
        x.sinA = p.kind == ir::PartKind::Cone ? static_cast<T>(kernels::coneSin(p.s)) : T(0);
        x.kind = p.kind == ir::PartKind::Cone       ? kernels::kPartCone
                 : p.kind == ir::PartKind::Sphere ? kernels::kPartSphere
                                                  : kernels::kPartCylinder;
      }
      q.pairNext = i + 1 < leaf.parts.size() && ir::oppositePlanes(p, leaf.parts[i + 1]);
      if (q.pairNext) { // the pair's second half-space is read from the first
        kernels::TablePart<T> &r = t.parts[leaf.firstPart + i + 1 - t.firstPart];
        for (int k = 0; k < 3; ++k)
          r.a[k] = static_cast<T>(leaf.parts[i + 1].a[k]);
        r.s = static_cast<T>(leaf.parts[i + 1].s);
        r.leaf = leaf.id;
        r.pairNext = 0;
        ++i;
      }
    }
  }
  // Items in BVH leaf order.
  for (size_t k = 0; k < n.bvhItems.size(); ++k) {
    const ir::Leaf &leaf = scene.leaves[scene.nodes[n.bvhItems[k]].leaf];
    const int32_t part = leaf.firstPart - t.firstPart;
    if (t.kind == kernels::kTableSpheres) {
      kernels::TableSphere<T> s{};
      const kernels::TablePart<T> &p = t.parts[part];
      std::copy(p.a, p.a + 3, s.c);
      s.r = p.s;
      s.part = part;
      t.spheres.push_back(s);
    } else {
      t.polys.push_back({part, static_cast<int32_t>(leaf.parts.size())});
    }
  }
  // The wide BVH, boxed as the interpreter boxes it.
  static_assert(kernels::kTableArity == ir::kWideBvhArity);
  auto nodeBox = [&](int w) -> const ir::Box & { return n.bvhFramed() ? n.bvhFrame->wideBoxes[w] : n.wideBvh[w].box; };
  auto itemBox = [&](int k) -> const ir::Box & {
    return n.bvhFramed() ? n.bvhFrame->itemBoxes[k] : scene.nodes[n.bvhItems[k]].bounds;
  };
  for (const ir::WideBvhNode &w : n.wideBvh) {
    kernels::TableNode<T> q{};
    q.count = w.count;
    for (int c = 0; c < kernels::kTableArity; ++c) {
      T box[6] = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY}; // empty: a miss
      if (c < w.count)
        ir::roundOutward(w.child[c] < 0 ? itemBox(-w.child[c] - 1) : nodeBox(w.child[c]), box);
      for (int k = 0; k < 3; ++k) {
        q.boxes.lo[k][c] = box[k];
        q.boxes.hi[k][c] = box[3 + k];
      }
      q.child[c] = c < w.count ? w.child[c] : 0;
    }
    t.nodes.push_back(q);
  }
  ir::roundOutward(nodeBox(0), t.box);
  t.depth = n.wideBvhDepth;
  if (n.bvhFramed()) { // as the interpreter's FrameT
    t.framed = true;
    ir::Real h1 = 0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        t.frame.r[r][c] = static_cast<T>(n.bvhFrame->rows[r][c]);
        t.frame.abs[r][c] = std::fabs(t.frame.r[r][c]);
      }
    for (int k = 0; k < 3; ++k) {
      const ir::Real c = (n.bounds.lo[k] + n.bounds.hi[k]) / 2;
      t.frame.c[k] = static_cast<T>(c);
      h1 += (n.bounds.hi[k] - n.bounds.lo[k]) / 2 + std::fabs(c - static_cast<ir::Real>(t.frame.c[k]));
    }
    t.frame.h1 = ir::roundUp<T>(h1);
  }
  return t;
}

template <class T> SceneTables<T> buildTables(const ir::Scene &scene) {
  SceneTables<T> all(scene.nodes.size());
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    if (tableKind(scene, static_cast<int>(i)) >= 0)
      all[i] = std::make_unique<const TableData<T>>(buildTable<T>(scene, static_cast<int>(i)));
  return all;
}

std::string tableSymbol(const std::string &prefix, size_t node, bool f32, const char *field) {
  return prefix + "_table" + std::to_string(node) + (f32 ? "_f32" : "_f64") + field;
}

template TableData<float> buildTable<float>(const ir::Scene &, int);
template TableData<double> buildTable<double>(const ir::Scene &, int);
template SceneTables<float> buildTables<float>(const ir::Scene &);
template SceneTables<double> buildTables<double>(const ir::Scene &);

} // namespace csgc::jit
