// bvh_union.cpp: the BVH builder's invariants, and the interpreter giving the
// same answers through a union's BVH as through the plain fold.
#include "compiler/interp/interpreter.h"
#include "compiler/ir/bvh.h"
#include "compiler/pipeline/pipeline.h"
#include "scene_builder.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <random>

using namespace csgc;
using namespace csgc::test;

namespace {

Box randomBox(std::mt19937 &rng) {
  std::uniform_real_distribution<double> pos(-1, 1), size(0.01, 0.3);
  Box b;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = pos(rng);
    b.hi[k] = b.lo[k] + size(rng);
  }
  return b;
}

std::vector<Box> randomBoxes(std::mt19937 &rng, int n) {
  std::vector<Box> boxes;
  for (int i = 0; i < n; ++i)
    boxes.push_back(randomBox(rng));
  return boxes;
}

bool contains(const Box &outer, const Box &inner) {
  for (int k = 0; k < 3; ++k)
    if (inner.lo[k] < outer.lo[k] || inner.hi[k] > outer.hi[k])
      return false;
  return true;
}

// 60 boxes that all fill nearly the same cube: no split lowers their SAH cost.
std::vector<Box> nearlyCoincident() {
  std::mt19937 jitter(11);
  std::uniform_real_distribution<double> small(0, 0.01);
  std::vector<Box> boxes;
  for (int i = 0; i < 60; ++i) {
    const Real dx = small(jitter), dy = small(jitter), dz = small(jitter);
    boxes.push_back(Box{{dx, dy, dz}, {1 + dx, 1 + dy, 1 + dz}});
  }
  return boxes;
}

// Every item once, leaves small, and every box holding what is below it.
void checkBvh(const std::vector<Box> &boxes, const std::vector<ir::BvhNode> &bvh,
              const std::vector<int> &items) {
  std::vector<int> seen(boxes.size(), 0);
  std::vector<int> stack{0};
  int visited = 0;
  while (!stack.empty()) {
    int i = stack.back();
    stack.pop_back();
    ++visited;
    const ir::BvhNode &n = bvh.at(i);
    if (n.count > 0) {
      CHECK(n.count <= ir::kBvhMaxLeafItems);
      for (int k = n.first; k < n.first + n.count; ++k) {
        ++seen.at(items.at(k));
        CHECK(contains(n.box, boxes[items[k]]));
      }
    } else {
      CHECK(contains(n.box, bvh.at(n.left).box));
      CHECK(contains(n.box, bvh.at(n.right).box));
      stack.push_back(n.left);
      stack.push_back(n.right);
    }
  }
  CHECK(visited == static_cast<int>(bvh.size()));
  for (int s : seen)
    CHECK(s == 1);
}

// 200 random spheres and boxes, some touching along x, a few differences
// (children with subtrees of their own) and one nested large union that gets
// a BVH of its own inside a BVH child.
ir::Scene randomUnion(unsigned seed, bool withBvh) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1, 1), rad(0.02, 0.2);
  SceneBuilder b;
  std::vector<int> kids;
  for (int i = 0; i < 170; ++i) {
    Vec3 c{pos(rng), pos(rng), pos(rng)};
    if (i % 3 == 0) {
      Real h = rad(rng);
      kids.push_back(b.box({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + h}));
    } else {
      kids.push_back(b.sphere(c, rad(rng)));
    }
  }
  for (int i = 0; i < 10; ++i) // a row of touching spheres: merges across children
    kids.push_back(b.sphere({-1 + 0.2 * i, 0.5, 0.5}, 0.1));
  for (int i = 0; i < 10; ++i) {
    Vec3 c{pos(rng), pos(rng), pos(rng)};
    int cube = b.box({c[0] - 0.2, c[1] - 0.2, c[2] - 0.2}, {c[0] + 0.2, c[1] + 0.2, c[2] + 0.2});
    int hole = b.sphere(c, 0.15);
    kids.push_back(b.subtract({cube, hole}));
  }
  std::vector<int> inner;
  for (int i = 0; i < 12; ++i)
    inner.push_back(b.sphere({0.1 * i - 0.6, -0.5, 0.2}, 0.07));
  int nested = b.unite(inner);
  int plate = b.box({-0.8, -0.6, 0.1}, {0.8, -0.4, 0.3});
  kids.push_back(b.intersect({nested, plate}));
  b.unite(kids);
  ir::Scene s = b.finish();
  if (withBvh)
    ir::buildBvhs(s);
  return s;
}

} // namespace

TEST_CASE("bvh: binned SAH builder invariants", "[bvh]") {
  std::mt19937 rng(7);
  for (int n : {1, 2, 5, 200, 1000}) {
    const std::vector<Box> boxes = randomBoxes(rng, n);
    std::vector<ir::BvhNode> bvh;
    std::vector<int> items;
    ir::buildBvh(boxes, bvh, items);
    REQUIRE(!bvh.empty());
    checkBvh(boxes, bvh, items);
    if (n >= 200) // a real hierarchy, not one long list
      CHECK(bvh.size() >= static_cast<size_t>(n / ir::kBvhMaxLeafItems));
  }
  // Coincident boxes cannot be split by centroid; leaves still stay small.
  std::vector<Box> same(50, Box{{0, 0, 0}, {1, 1, 1}});
  std::vector<ir::BvhNode> bvh;
  std::vector<int> items;
  ir::buildBvh(same, bvh, items);
  checkBvh(same, bvh, items);
  // Boxes that all fill nearly the same cube: no split lowers the SAH cost,
  // so leaves grow past kBvhLeafItems, and are still split past the bound.
  const std::vector<Box> overlapping = nearlyCoincident();
  ir::buildBvh(overlapping, bvh, items);
  checkBvh(overlapping, bvh, items);
  int largest = 0;
  for (const ir::BvhNode &n : bvh)
    largest = std::max(largest, n.count);
  CHECK(largest > ir::kBvhLeafItems);
}

// The wide hierarchy: every item once, every node of 1..arity children with
// the box of exactly what is below it, and the levels counted right.
void checkWide(const std::vector<Box> &boxes, const std::vector<ir::BvhNode> &bvh, const std::vector<int> &items) {
  std::vector<Box> itemBoxes;
  for (int i : items)
    itemBoxes.push_back(boxes[i]);
  std::vector<Box> nodeBoxes;
  for (const ir::BvhNode &n : bvh)
    nodeBoxes.push_back(n.box);
  std::vector<ir::WideBvhNode> wide;
  const int levels = ir::collapseBvh(bvh, nodeBoxes, itemBoxes, wide);
  REQUIRE(!wide.empty());
  std::vector<int> seen(items.size(), 0), reached(wide.size(), 0);
  int deepest = 0;
  std::vector<std::pair<int, int>> stack{{0, 1}};
  while (!stack.empty()) {
    auto [w, level] = stack.back();
    stack.pop_back();
    ++reached.at(w);
    deepest = std::max(deepest, level);
    const ir::WideBvhNode &n = wide[w];
    REQUIRE(n.count >= 1);
    REQUIRE(n.count <= ir::kWideBvhArity);
    Box exact;
    for (int c = 0; c < n.count; ++c) {
      const int child = n.child[c];
      if (child < 0) {
        ++seen.at(-child - 1);
        exact.include(itemBoxes[-child - 1]);
      } else {
        CHECK(child > w); // children follow their parents
        exact.include(wide.at(child).box);
        stack.push_back({child, level + 1});
      }
    }
    CHECK(exact.lo == n.box.lo);
    CHECK(exact.hi == n.box.hi);
  }
  CHECK(levels == deepest);
  for (int r : reached)
    CHECK(r == 1);
  for (int s : seen)
    CHECK(s == 1);
}

TEST_CASE("bvh: the wide hierarchy holds every item once, boxed exactly", "[bvh]") {
  std::mt19937 rng(5);
  for (int n : {1, 3, 4, 5, 17, 200, 1000}) {
    INFO(n << " boxes");
    const std::vector<Box> boxes = randomBoxes(rng, n);
    std::vector<ir::BvhNode> bvh;
    std::vector<int> items;
    ir::buildBvh(boxes, bvh, items);
    checkWide(boxes, bvh, items);
  }
  // Leaves of more items than a wide node holds (nearly coincident boxes).
  const std::vector<Box> overlapping = nearlyCoincident();
  std::vector<ir::BvhNode> bvh;
  std::vector<int> items;
  ir::buildBvh(overlapping, bvh, items);
  checkWide(overlapping, bvh, items);
  // 1000 small random boxes: the wide tree has fewer nodes than the binary
  // one and is about half as deep.
  const std::vector<Box> many = randomBoxes(rng, 1000);
  ir::buildBvh(many, bvh, items);
  std::vector<Box> itemBoxes, nodeBoxes;
  for (int i : items)
    itemBoxes.push_back(many[i]);
  for (const ir::BvhNode &n : bvh)
    nodeBoxes.push_back(n.box);
  std::vector<ir::WideBvhNode> wide;
  std::function<int(int)> depth = [&](int b) {
    return bvh[b].count > 0 ? 1 : 1 + std::max(depth(bvh[b].left), depth(bvh[b].right));
  };
  CHECK(ir::collapseBvh(bvh, nodeBoxes, itemBoxes, wide) <= (depth(0) + 2) / 2 + 1);
  CHECK(wide.size() < bvh.size());
}

TEST_CASE("bvh: built for large bounded unions only", "[bvh]") {
  ir::Scene s = randomUnion(1, true);
  CHECK(!s.nodes[s.root].bvh.empty());
  CHECK(s.nodes[s.root].bvhItems.size() == s.nodes[s.root].children.size());
  int withBvh = 0;
  for (const ir::Node &n : s.nodes)
    withBvh += !n.bvh.empty();
  CHECK(withBvh == 2); // the root and the nested union of 12
  CHECK(ir::dump(s).find("  bvh 0 ") != std::string::npos);
  CHECK(ir::dump(s).find("  wide 0 ") != std::string::npos);
  CHECK(s.nodes[s.root].wideBvhDepth > 0);

  SceneBuilder b;
  std::vector<int> kids;
  for (int i = 0; i < 20; ++i)
    kids.push_back(b.sphere({Real(i), 0, 0}, 0.4));
  kids.push_back(b.halfSpace({0, 0, 1}, -5)); // unbounded child: no BVH
  b.unite(kids);
  ir::Scene u = b.finish();
  ir::buildBvhs(u);
  CHECK(u.nodes[u.root].bvh.empty());
}

TEMPLATE_TEST_CASE("bvh: interpreter answers match the plain fold", "[bvh]", float, double) {
  using T = TestType;
  for (unsigned seed : {1u, 2u, 3u}) {
    Interpreter<T> plain(randomUnion(seed, false));
    Interpreter<T> fast(randomUnion(seed, true));
    std::mt19937 rng(seed * 101);
    std::uniform_real_distribution<double> u(-1, 1), far(-3, 3);
    std::vector<RayHit<T>> ca, cb;
    int hits = 0;
    for (int r = 0; r < 1500; ++r) {
      T o[3], d[3];
      for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<T>(r % 2 ? far(rng) : u(rng)); // outside and inside the cloud
        d[k] = static_cast<T>(u(rng));
      }
      if (r % 5 == 0) { // axis-aligned: zero direction components, touching rows
        d[0] = 1, d[1] = 0, d[2] = 0;
        if (r % 10 == 0)
          o[1] = 0.5, o[2] = T(0.5) + T(0.09) * static_cast<T>(u(rng));
      }
      T tmin = r % 3 == 0 ? T(0) : static_cast<T>(u(rng));
      T pa = plain.phi(o, d, tmin), pb = fast.phi(o, d, tmin);
      if (pa != pb) {
        auto sa = plain.spans(o, d), sb = fast.spans(o, d);
        std::string msg = "tmin " + std::to_string(tmin) + "\nplain:";
        for (auto &x : sa) msg += " [" + std::to_string(x.t0) + "," + std::to_string(x.t1) + "]";
        msg += "\nfast:";
        for (auto &x : sb) msg += " [" + std::to_string(x.t0) + "," + std::to_string(x.t1) + "]";
        FAIL(msg);
      }
      hits += std::isfinite(pa);
      RayHit<T> ha = plain.hit(o, d, tmin), hb = fast.hit(o, d, tmin);
      REQUIRE(ha.t == hb.t);
      REQUIRE(ha.entering == hb.entering);
      REQUIRE(ha.leaf == hb.leaf);
      for (int k = 0; k < 3; ++k)
        REQUIRE(ha.normal[k] == hb.normal[k]);
      plain.crossings(o, d, tmin, ca);
      fast.crossings(o, d, tmin, cb);
      REQUIRE(ca.size() == cb.size());
      for (size_t i = 0; i < ca.size(); ++i)
        REQUIRE(ca[i].t == cb[i].t);
      auto sa = plain.spans(o, d), sb = fast.spans(o, d);
      REQUIRE(sa.size() == sb.size());
      for (size_t i = 0; i < sa.size(); ++i) {
        REQUIRE(sa[i].t0 == sb[i].t0);
        REQUIRE(sa[i].t1 == sb[i].t1);
      }
    }
    CHECK(hits > 300); // the rays really meet the scene
  }
}

namespace {

// A sponge-like solid: a box minus a union of many bars and balls (its BVH
// sits below the root, so the interpreter's first crossing looks through a
// window first), then minus a half-space, with an intersection on the spine.
// A turn as OpenSCAD exports one: rotations about x, y and z (20, 35 and 50
// degrees) with the matrix entries rounded to 6 digits, so the faces of a
// turned box are orthogonal only to ~1e-6.
Affine exportedTurn() {
  const Real k = 3.14159265358979323846264338327950288L / 180;
  const Real ax = 20 * k, ay = 35 * k;
  const Affine rx{{{1, 0, 0, 0}, {0, std::cos(ax), -std::sin(ax), 0}, {0, std::sin(ax), std::cos(ax), 0}}};
  const Affine ry{{{std::cos(ay), 0, std::sin(ay), 0}, {0, 1, 0, 0}, {-std::sin(ay), 0, std::cos(ay), 0}}};
  Affine m = ir::compose(rotationZ(50), ir::compose(ry, rx));
  for (auto &row : m)
    for (Real &v : row)
      v = std::round(v * 1e6L) / 1e6L;
  return m;
}

ir::Scene randomSponge(unsigned seed, bool withBvh, bool turned = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1, 1), thin(0.03, 0.12);
  SceneBuilder b;
  const Affine turn = exportedTurn();
  // Boxes folded through the turn (as lowering folds a multmatrix), balls
  // moved by it.
  auto box = [&](Vec3 lo, Vec3 hi) { return turned ? b.folded(b.box(lo, hi), turn) : b.box(lo, hi); };
  auto ball = [&](Vec3 c, Real r) { return b.sphere(turned ? ir::applyPoint(turn, c) : c, r); };
  int body = b.intersect({box({-1, -1, -1}, {1, 1, 1}), ball({0, 0, 0}, 1.6)});
  std::vector<int> cutters{body};
  for (int i = 0; i < 60; ++i) {
    double c1 = pos(rng), c2 = pos(rng), h = thin(rng);
    switch (i % 4) {
    case 0: cutters.push_back(box({-1.2, c1 - h, c2 - h}, {1.2, c1 + h, c2 + h})); break;
    case 1: cutters.push_back(box({c1 - h, -1.2, c2 - h}, {c1 + h, 1.2, c2 + h})); break;
    case 2: cutters.push_back(box({c1 - h, c2 - h, -1.2}, {c1 + h, c2 + h, 1.2})); break;
    default: cutters.push_back(ball({c1, c2, pos(rng)}, 3 * h)); break;
    }
  }
  std::vector<int> bars(cutters.begin() + 1, cutters.end());
  int holes = b.subtract({body, b.unite(bars)});
  b.subtract({holes, b.halfSpace({0.3, 0.4, 0.866}, -0.8)});
  ir::Scene s = b.finish();
  if (withBvh)
    ir::buildBvhs(s);
  return s;
}

// phi and hit of the two interpreters agree bit for bit; returns phi.
template <class T>
T requireSameFirstCrossing(const Interpreter<T> &plain, const Interpreter<T> &fast, const T o[3], const T d[3],
                           T tmin) {
  const T pa = plain.phi(o, d, tmin), pb = fast.phi(o, d, tmin);
  REQUIRE(pa == pb);
  const RayHit<T> ha = plain.hit(o, d, tmin), hb = fast.hit(o, d, tmin);
  REQUIRE(ha.t == hb.t);
  REQUIRE(ha.leaf == hb.leaf);
  REQUIRE(ha.entering == hb.entering);
  for (int k = 0; k < 3; ++k)
    REQUIRE(ha.normal[k] == hb.normal[k]);
  return pa;
}

} // namespace

TEMPLATE_TEST_CASE("bvh: a difference's first crossing through a window matches the plain fold", "[bvh]", float,
                   double) {
  using T = TestType;
  for (unsigned seed : {4u, 5u}) {
    ir::Scene withBvh = randomSponge(seed, true);
    int below = 0;
    for (size_t i = 0; i < withBvh.nodes.size(); ++i)
      below += !withBvh.nodes[i].bvh.empty() && static_cast<int>(i) != withBvh.root;
    REQUIRE(below == 1);
    Interpreter<T> plain(randomSponge(seed, false));
    Interpreter<T> fast(withBvh);
    std::mt19937 rng(seed * 31);
    std::uniform_real_distribution<double> u(-1, 1), far(-4, 4);
    int hits = 0, deep = 0;
    for (int r = 0; r < 3000; ++r) {
      T o[3], d[3];
      for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<T>(r % 2 ? far(rng) : u(rng));
        d[k] = static_cast<T>(u(rng));
      }
      if (r % 7 == 0)
        d[0] = 1, d[1] = 0, d[2] = 0;
      T tmin = r % 3 == 0 ? T(0) : static_cast<T>(u(rng));
      INFO("ray " << r);
      const T pa = requireSameFirstCrossing(plain, fast, o, d, tmin);
      if (std::isfinite(pa)) {
        ++hits;
        // Past the first window (1/64 of the extent from the entry into the
        // body's box): the second pass decided.
        T enter = -std::numeric_limits<T>::infinity();
        for (int k = 0; k < 3; ++k)
          if (d[k] != 0)
            enter = std::max(enter, std::min((-1 - o[k]) / d[k], (1 - o[k]) / d[k]));
        deep += pa - std::max(enter, tmin) > T(0.2);
      }
    }
    CHECK(hits > 800);
    CHECK(deep > 100);
  }
}

TEMPLATE_TEST_CASE("bvh: a union of turned boxes gets a BVH in their frame, with the plain fold's answers",
                   "[bvh]", float, double) {
  using T = TestType;
  for (unsigned seed : {6u, 7u}) {
    ir::Scene withBvh = randomSponge(seed, true, true);
    const ir::Node *cut = nullptr;
    for (const ir::Node &n : withBvh.nodes)
      if (!n.bvh.empty())
        cut = &n;
    REQUIRE(cut);
    REQUIRE(cut->bvhFramed());
    REQUIRE(cut->bvhFrame->nodeBoxes.size() == cut->bvh.size());
    REQUIRE(cut->bvhFrame->itemBoxes.size() == cut->bvhItems.size());
    // The frame's rows are the turn's columns (a box's face normals), up to
    // sign and order, orthonormal.
    const Affine turn = exportedTurn();
    for (const Vec3 &row : cut->bvhFrame->rows) {
      CHECK(std::fabs(ir::length(row) - 1) < 1e-15L);
      Real best = 0;
      for (int c = 0; c < 3; ++c)
        best = std::max(best, std::fabs(row[0] * turn[0][c] + row[1] * turn[1][c] + row[2] * turn[2][c]));
      CHECK(best > 1 - 1e-5L);
    }
    // Every child lies in its frame box: its world box's corners do, and a
    // turned bar's frame box is nearly its own size (far tighter than its
    // world box).
    Real frameArea = 0, worldArea = 0;
    for (size_t k = 0; k < cut->bvhItems.size(); ++k) {
      const ir::Box &fb = cut->bvhFrame->itemBoxes[k], &wb = withBvh.nodes[cut->bvhItems[k]].bounds;
      auto area = [](const ir::Box &b) {
        Real x = b.hi[0] - b.lo[0], y = b.hi[1] - b.lo[1], z = b.hi[2] - b.lo[2];
        return 2 * (x * y + y * z + z * x);
      };
      frameArea += area(fb);
      worldArea += area(wb);
    }
    CHECK(frameArea < 0.7L * worldArea);

    Interpreter<T> plain(randomSponge(seed, false, true));
    Interpreter<T> fast(withBvh);
    std::mt19937 rng(seed * 37);
    std::uniform_real_distribution<double> u(-1, 1), far(-4, 4);
    int hits = 0;
    for (int r = 0; r < 4000; ++r) {
      T o[3], d[3];
      for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<T>(r % 2 ? far(rng) : u(rng));
        d[k] = static_cast<T>(u(rng));
      }
      if (r % 7 == 0) // along a turned axis (the frame's direction components all nonzero)
        for (int k = 0; k < 3; ++k)
          d[k] = static_cast<T>(turn[k][r % 3]);
      if (r % 11 == 0) // along a world axis (zero direction components)
        d[0] = 0, d[1] = 1, d[2] = 0;
      T tmin = r % 3 == 0 ? T(0) : static_cast<T>(u(rng));
      INFO("ray " << r);
      const T pa = requireSameFirstCrossing(plain, fast, o, d, tmin);
      std::vector<RayHit<T>> ca, cb;
      plain.crossings(o, d, tmin, ca);
      fast.crossings(o, d, tmin, cb);
      REQUIRE(ca.size() == cb.size());
      for (size_t k = 0; k < ca.size(); ++k)
        REQUIRE(ca[k].t == cb[k].t);
      hits += std::isfinite(pa);
    }
    CHECK(hits > 1000);

    // Rays from far away (where mapping the origin into the frame rounds
    // most) aimed at the turned bars' corners, give or take a little: the
    // widened frame boxes must not cull a bar such a ray grazes.
    std::vector<std::array<Real, 3>> corners;
    for (const ir::Leaf &leaf : withBvh.leaves) {
      if (leaf.kindName != "cube" || leaf.parts.size() != 6)
        continue;
      for (int c = 0; c < 8; ++c) { // planes 0/1, 2/3, 4/5 are the slabs' sides
        const ir::Part &p0 = leaf.parts[c & 1], &p1 = leaf.parts[2 + ((c >> 1) & 1)],
                       &p2 = leaf.parts[4 + ((c >> 2) & 1)];
        auto det = [](const Vec3 &a, const Vec3 &b, const Vec3 &c3) {
          return a[0] * (b[1] * c3[2] - b[2] * c3[1]) - a[1] * (b[0] * c3[2] - b[2] * c3[0]) +
                 a[2] * (b[0] * c3[1] - b[1] * c3[0]);
        };
        const Real dd = det(p0.a, p1.a, p2.a);
        std::array<Real, 3> x;
        for (int k = 0; k < 3; ++k) { // Cramer's rule on the three planes
          Vec3 c0{p0.a[0], p1.a[0], p2.a[0]}, c1{p0.a[1], p1.a[1], p2.a[1]}, c2{p0.a[2], p1.a[2], p2.a[2]};
          const Vec3 rhs{p0.s, p1.s, p2.s};
          (k == 0 ? c0 : k == 1 ? c1 : c2) = rhs;
          x[k] = det(c0, c1, c2) / dd;
        }
        corners.push_back(x);
      }
    }
    REQUIRE(corners.size() > 100);
    std::uniform_real_distribution<double> jitter(-1e-5, 1e-5), dist(30, 300);
    int grazing = 0;
    for (size_t r = 0; r < 3 * corners.size(); ++r) {
      const auto &c = corners[r % corners.size()];
      Real dir[3] = {u(rng), u(rng), u(rng)};
      const Real len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]), away = dist(rng);
      T o[3], d[3];
      for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<T>(c[k] + away * dir[k] / len);
        d[k] = static_cast<T>(c[k] + jitter(rng) - static_cast<Real>(o[k]));
      }
      INFO("corner ray " << r);
      T pa = plain.phi(o, d, T(0)), pb = fast.phi(o, d, T(0));
      REQUIRE(pa == pb);
      RayHit<T> ha = plain.hit(o, d, T(0)), hb = fast.hit(o, d, T(0));
      REQUIRE(ha.leaf == hb.leaf);
      REQUIRE(ha.t == hb.t);
      grazing += std::isfinite(pa);
    }
    CHECK(grazing > 100);
  }
}

TEST_CASE("bvh: unions of axis-aligned boxes or of balls keep world boxes", "[bvh]") {
  ir::Scene s = randomSponge(4, true, false);
  for (const ir::Node &n : s.nodes)
    CHECK(!n.bvhFramed());
}

TEST_CASE("bvh: lowering groups a difference's subtracted children", "[bvh]") {
  std::string src = "difference() {\n  cube(10, center=true);\n";
  for (int i = 0; i < 12; ++i)
    src += "  translate([" + std::to_string(i - 6) + ", 0, 0]) cube([0.5, 20, 0.5], center=true);\n";
  src += "}\n";
  Compilation c(std::make_shared<SourceBuffer>("sponge.csg", src));
  compileSource(c);
  REQUIRE(c.scene);
  const ir::Scene &s = *c.scene;
  const ir::Node &root = s.nodes[s.root];
  REQUIRE(root.kind == ir::NodeKind::Difference);
  REQUIRE(root.children.size() == 2);
  const ir::Node &cut = s.nodes[root.children[1]];
  CHECK(cut.kind == ir::NodeKind::Union);
  CHECK(cut.children.size() == 12);
  CHECK(!cut.bvh.empty());
  // A ray along x through the bars at x = -5..5: 10 pieces of the cube survive.
  Interpreter<double> in(s);
  const double o[3] = {-20, 0, 0}, d[3] = {1, 0, 0};
  CHECK(in.spans(o, d).size() == 10);
  CHECK(in.phi(o, d, 0) == Approx(15.25));
}
