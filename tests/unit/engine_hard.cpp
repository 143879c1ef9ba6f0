// engine_hard.cpp: the hard cases of NUMERICS.md (last section), in float and
// double on every backend and in long double on the reference interpreter.
// Expected values are computed in long double from the inputs as rounded to
// T; errors are bounded by K * epsilon(T) * (the scale of the problem).
#include "engine_expect.h"

#include <random>

using namespace csgc;
using namespace csgc::test;

namespace {

using LD = long double;
const LD kInf = std::numeric_limits<LD>::infinity();

template <class T> LD R(LD x) { return static_cast<LD>(static_cast<T>(x)); }

// |got - want| <= k epsilon(T) scale: the stated error bound.
template <class T> bool within(T got, LD want, LD scale, LD k = 8) {
  if (std::isinf(want))
    return std::isinf(got) && (got > 0) == (want > 0);
  return std::fabs(static_cast<LD>(got) - want) <= k * static_cast<LD>(std::numeric_limits<T>::epsilon()) * scale;
}

template <class T> struct Ray {
  T o[3], d[3];
  Ray(LD ox, LD oy, LD oz, LD dx, LD dy, LD dz)
      : o{static_cast<T>(ox), static_cast<T>(oy), static_cast<T>(oz)},
        d{static_cast<T>(dx), static_cast<T>(dy), static_cast<T>(dz)} {}
};

} // namespace

TEMPLATE_TEST_CASE("hard: far small sphere", "[engine][hard]", float, double, long double) {
  using T = TestType;
  for (LD dist : {LD(1e3), LD(1e4), LD(1e5)}) {
    SceneBuilder b;
    b.sphere({dist, 0, 0}, 1);
    forEachAsker<T>(b.finish(), [&](auto ask, T) {
      for (LD off : {LD(0.5), LD(0.99)}) {
        Ray<T> r(0, off, 0, 1, 0, 0);
        LD y = R<T>(off), half = std::sqrt(1 - y * y);
        Answer<T> a = ask(r.o, r.d, T(0));
        INFO("distance " << static_cast<double>(dist) << " offset " << static_cast<double>(off));
        REQUIRE(a.crossings.size() == 2);
        CHECK(within(a.crossings[0].t, R<T>(dist) - half, dist));
        CHECK(within(a.crossings[1].t, R<T>(dist) + half, dist));
      }
    });
  }
}

TEMPLATE_TEST_CASE("hard: huge sphere from just outside", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  b.sphere({0, 0, -1e6}, 1e6); // its top at z = 0
  forEachAsker<T>(b.finish(), [&](auto ask, T extent) {
    Ray<T> r(0, 0, 1e-3, 0, 0, -1);
    Answer<T> a = ask(r.o, r.d, T(0));
    CHECK(a.crossings.size() == 2);
    CHECK(within(a.t, R<T>(1e-3), extent));
    CHECK(a.normal[2] > T(0.99));
  });
}

TEMPLATE_TEST_CASE("hard: tangent rays and rays starting on a surface", "[engine][hard]", float, double,
                   long double) {
  using T = TestType;
  SceneBuilder b;
  b.sphere({0, 0, 0}, 1);
  forEachAsker<T>(b.finish(), [&](auto ask, T extent) {
    const T tol = kernels::tolerance(T(0), extent);
    Ray<T> tangent(-5, 1, 0, 1, 0, 0);
    CHECK(std::isinf(ask(tangent.o, tangent.d, T(0)).t));
    // On the surface: out along the normal, in against it, and tangentially.
    Ray<T> out(1, 0, 0, 1, 0, 0), in(1, 0, 0, -1, 0, 0), along(1, 0, 0, 0, 1, 0);
    Answer<T> ao = ask(out.o, out.d, T(0));
    CHECK(ao.t == 0);
    REQUIRE(ao.crossings.size() == 1);
    CHECK_FALSE(ao.crossings[0].entering);
    Answer<T> ai = ask(in.o, in.d, T(0));
    CHECK(ai.t == 0);
    REQUIRE(ai.crossings.size() == 2);
    CHECK(ai.crossings[0].entering);
    CHECK(within(ai.crossings[1].t, 2, 1));
    CHECK(std::isinf(ask(along.o, along.d, T(0)).t));
    // A surface point that binary cannot hold exactly still gives 0 (within
    // the tolerance below tmin counts as tmin).
    Ray<T> o2(0.6L, 0.8L, 0, 0.6L, 0.8L, 0), i2(0.6L, 0.8L, 0, -0.6L, -0.8L, 0);
    CHECK(ask(o2.o, o2.d, T(0)).t <= tol);
    CHECK(ask(i2.o, i2.d, T(0)).t <= tol);
  });
}

TEMPLATE_TEST_CASE("hard: far translated, non-uniformly scaled sphere", "[engine][hard]", float, double,
                   long double) {
  using T = TestType;
  SceneBuilder b;
  int e = b.sphere({0, 0, 0}, 1);
  b.mapped(e, ir::compose(translation(1e6, 0, 0), scaling(2, 1, 1)));
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    Ray<T> r(1e6 - 10, 0.5, 0, 3, 0, 0); // non-unit direction: t in units of |d|
    Answer<T> a = ask(r.o, r.d, T(0));
    REQUIRE(a.crossings.size() == 2);
    const LD half = 2 * std::sqrt(LD(0.75));
    CHECK(within(a.crossings[0].t, (10 - half) / 3, 1e6));
    CHECK(within(a.crossings[1].t, (10 + half) / 3, 1e6));
    CHECK(a.normal[0] < 0);
    CHECK(a.normal[1] > 0);
  });
}

TEMPLATE_TEST_CASE("hard: cylinder rays", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  b.infiniteCylinder({0, 0, 0}, {0, 0, 1}, 1);
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    Ray<T> inside(0.5, 0, 0, 0, 0, 1), outside(2, 0, 0, 0, 0, -1), onLine(1, 0, 0, 0, 0, 1);
    CHECK(std::isinf(ask(inside.o, inside.d, T(0)).t));
    CHECK(ask(inside.o, inside.d, T(0)).crossings.empty());
    CHECK(std::isinf(ask(outside.o, outside.d, T(0)).t));
    CHECK(std::isinf(ask(onLine.o, onLine.d, T(0)).t)); // the whole line is in the closed solid
    Ray<T> tangent(-5, 1, 0, 1, 0, 0);
    CHECK(std::isinf(ask(tangent.o, tangent.d, T(0)).t));
    for (LD angle : {LD(1e-4), LD(1e-6)}) {
      Ray<T> r(0, 0, 0, std::sin(angle), 0, std::cos(angle));
      LD want = 1 / static_cast<LD>(r.d[0]);
      Answer<T> a = ask(r.o, r.d, T(0));
      INFO("angle " << static_cast<double>(angle));
      REQUIRE(a.crossings.size() == 1);
      CHECK(within(a.t, want, want));
      CHECK(a.normal[0] > T(0.99));
    }
  });
}

TEMPLATE_TEST_CASE("hard: thin far cylinder", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  b.infiniteCylinder({1e4, 0, 0}, {0, 0, 1}, 0.01);
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    Ray<T> r(0, 0, 0, 1, 0, 0);
    Answer<T> a = ask(r.o, r.d, T(0));
    REQUIRE(a.crossings.size() == 2);
    CHECK(within(a.crossings[0].t, R<T>(1e4) - R<T>(0.01), 1e4));
    CHECK(within(a.crossings[1].t, R<T>(1e4) + R<T>(0.01), 1e4));
  });
}

TEMPLATE_TEST_CASE("hard: cone rays", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  b.cone({0, 0, 0}, {0, 0, 1}, 45);
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    Ray<T> axis(0, 0, -2, 0, 0, 1);
    Answer<T> a = ask(axis.o, axis.d, T(0));
    REQUIRE(a.crossings.size() == 1);
    CHECK(within(a.t, 2, 2, 1e5)); // through the apex: ill-conditioned, sqrt(eps)-like
    Ray<T> sideways(-5, 0, 0, 1, 0, 0);
    CHECK(std::isinf(ask(sideways.o, sideways.d, T(0)).t)); // touches the apex only
    Ray<T> generator(-1, 0, 0, 1, 0, 1);
    Answer<T> g = ask(generator.o, generator.d, T(0));
    REQUIRE(g.crossings.size() == 1);
    CHECK(within(g.t, 0.5, 1));
    Ray<T> mirror(-5, 0, -3, 1, 0, 0), between(5, -10, 0, 0, 1, 0);
    CHECK(std::isinf(ask(mirror.o, mirror.d, T(0)).t));
    CHECK(std::isinf(ask(between.o, between.d, T(0)).t));
    // On the surface line: either the ray from the apex on, or nothing.
    Ray<T> onSurface(-1, 0, -1, 1, 0, 1);
    Answer<T> s = ask(onSurface.o, onSurface.d, T(0));
    CHECK(s.crossings.size() <= 1);
    if (!s.crossings.empty())
      CHECK(within(s.t, 1, 1, 1e5));
  });
}

TEMPLATE_TEST_CASE("hard: very narrow and very wide cones", "[engine][hard]", float, double, long double) {
  using T = TestType;
  for (LD degrees : {LD(0.01), LD(89.99)}) {
    SceneBuilder b;
    b.cone({0, 0, 0}, {0, 0, 1}, degrees);
    const LD tanA = std::tan(degrees * 3.14159265358979323846264338327950288L / 180);
    forEachAsker<T>(b.finish(), [&](auto ask, T) {
      // A horizontal ray at height z meets the nappe where |x| = z tan(angle).
      const LD z = degrees < 1 ? 100 : 1, x0 = degrees < 1 ? -1 : -1e4;
      Ray<T> r(x0, 0, z, 1, 0, 0);
      Answer<T> a = ask(r.o, r.d, T(0));
      INFO("angle " << static_cast<double>(degrees));
      CHECK_FALSE(std::isnan(a.t));
      REQUIRE(a.crossings.size() == 2);
      const LD want = -x0 - z * tanA;
      // cos and sin of the angle are each rounded to T (a thin cone's cos is
      // 1.0f, its sin is not), so tan(angle) is off by a few eps: the
      // surface moves by z tan(angle) eps, besides the usual eps |x0|. The
      // scene keeps only cos, in long double, and sin comes from it: an
      // error eps_LD in cos moves the surface by z eps_LD / (cos sin), which
      // counts where T is long double.
      const LD cosA = std::cos(degrees * 3.14159265358979323846264338327950288L / 180);
      const LD ldInT = std::numeric_limits<LD>::epsilon() / static_cast<LD>(std::numeric_limits<T>::epsilon());
      const LD scale = -x0 + z * tanA + ldInT * z / (cosA * std::sqrt((1 - cosA) * (1 + cosA)));
      CHECK(within(a.t, want, scale, 64));
    });
  }
}

TEMPLATE_TEST_CASE("hard: half-space rays in the plane", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  b.halfSpace({0, 0, 1}, 0); // z <= 0
  b.box({10, 0, 0}, {11, 1, 1});
  b.unite({0, 1});
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    for (LD z : {LD(0), LD(1e-30), LD(-1e-30)})
      for (T dz : {T(0), -T(0)}) {
        T o[3] = {0, 5, static_cast<T>(z)}, d[3] = {1, 0, dz};
        Answer<T> a = ask(o, d, T(0));
        CHECK(std::isinf(a.t));
        CHECK(a.crossings.empty());
      }
    // In the top face plane of the box (z = 1) with a -0 component: the face
    // is in the closed solid, so the ray enters and leaves there.
    T o[3] = {0, 0.5, 1}, d[3] = {1, -T(0), -T(0)};
    Answer<T> a = ask(o, d, T(0));
    REQUIRE(a.crossings.size() == 2);
    CHECK(a.crossings[0].t == 10);
    CHECK(a.crossings[1].t == 11);
    // Along an edge of the box.
    T oe[3] = {20, 1, 1}, de[3] = {-1, 0, 0};
    Answer<T> e = ask(oe, de, T(0));
    REQUIRE(e.crossings.size() == 2);
    CHECK(e.crossings[0].t == 9);
  });
}

TEMPLATE_TEST_CASE("hard: boxes sharing a face through different transforms", "[engine][hard]", float,
                   double, long double) {
  using T = TestType;
  for (bool map : {false, true}) {
    SceneBuilder b;
    int a = b.box({0, 0, 0}, {1, 1, 1});
    int c = b.box({0, 0, 0}, {1, 1, 1});
    // scale(0.7) then translate(1): x from 1 to 1.7, sharing A's face x = 1.
    const ir::Affine m = ir::compose(translation(1, 0, 0), scaling(0.7L, 0.7L, 0.7L));
    if (map)
      b.mapped(c, m);
    else
      b.folded(c, m);
    b.unite({a, c});
    forEachAsker<T>(b.finish(), [&](auto ask, T) {
      std::mt19937 rng(42);
      std::uniform_real_distribution<double> u(0.1, 0.6);
      int gaps = 0;
      for (int i = 0; i < 300; ++i) {
        LD y0 = u(rng), z0 = u(rng), y1 = u(rng), z1 = u(rng);
        Ray<T> r(-1, y0, z0, 3.5, y1 - y0, z1 - z0);
        Answer<T> ans = ask(r.o, r.d, T(0));
        gaps += ans.crossings.size() != 2;
      }
      INFO("mapped " << map);
      CHECK(gaps == 0);
    });
  }
}

TEMPLATE_TEST_CASE("hard: difference with a coplanar cut through a transform", "[engine][hard]", float,
                   double, long double) {
  using T = TestType;
  SceneBuilder b;
  int a = b.box({0, 0, 0}, {2, 1, 1});
  int c = b.box({0, 0, 0}, {1, 1, 1});
  // y from 0.7 to 0.3 * 1 + 0.7 = 1 (rounded): the cut's top is A's top.
  b.folded(c, ir::compose(translation(1, 0.7L, -0.5), scaling(2, 0.3L, 2)));
  b.subtract({a, c});
  forEachAsker<T>(b.finish(), [&](auto ask, T) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.05, 0.95), s(-0.2, 0.2);
    int speckles = 0;
    for (int i = 0; i < 300; ++i) {
      Ray<T> r(1 + u(rng), 2, u(rng), s(rng) * 0.1, -1, s(rng) * 0.1);
      Answer<T> ans = ask(r.o, r.d, T(0));
      // The first crossing is the cut's floor at y = 0.7 (t about 1.3), facing up.
      bool ok = ans.crossings.size() == 2 && std::fabs(ans.t - T(1.3)) < T(0.01) && ans.normal[1] > T(0.99);
      speckles += !ok;
      if (!ok && speckles == 1) {
        INFO("first bad ray: t " << ans.t << " crossings " << ans.crossings.size() << " normal y " << ans.normal[1]);
        CHECK(ok);
      }
    }
    CHECK(speckles == 0);
  });
}

TEMPLATE_TEST_CASE("hard: tangent spheres", "[engine][hard]", float, double, long double) {
  using T = TestType;
  SceneBuilder b;
  int a = b.sphere({-1, 0, 0}, 1);
  int c = b.sphere({1, 0, 0}, 1);
  b.unite({a, c});
  b.intersect({a, c});
  ir::Scene uni = b.finish(2), inter = b.finish(3);
  forEachAsker<T>(uni, [&](auto ask, T) {
    Ray<T> r(-5, 0, 0, 1, 0, 0), through(0, -5, 0, 0, 1, 0);
    Answer<T> x = ask(r.o, r.d, T(0));
    REQUIRE(x.crossings.size() == 2); // the touching point merges
    CHECK(within(x.crossings[1].t, 7, 7));
    CHECK(std::isinf(ask(through.o, through.d, T(0)).t));
  });
  forEachAsker<T>(inter, [&](auto ask, T) {
    Ray<T> r(-5, 0, 0, 1, 0, 0);
    CHECK(std::isinf(ask(r.o, r.d, T(0)).t)); // a single point: not solid
  });
}

TEMPLATE_TEST_CASE("hard: A with its own complement, through T and T^-1", "[engine][hard]", float, double,
                   long double) {
  using T = TestType;
  const ir::Affine t = ir::compose(translation(0.3, -0.7, 0.11), ir::compose(rotationZ(33), scaling(1.3, 0.7, 2.1)));
  const ir::Affine tInv = ir::inverse(t);
  auto build = [&](bool complement, bool map) {
    SceneBuilder b;
    int a = b.box({0, 0, 0}, {1, 1, 1});
    int a2 = b.box({0, 0, 0}, {1, 1, 1});
    if (map)
      b.mapped(a2, ir::compose(tInv, t));
    else
      b.folded(b.folded(a2, t), tInv);
    if (complement) {
      int big = b.box({-5, -5, -5}, {5, 5, 5});
      int comp = b.subtract({big, a2});
      b.intersect({a, comp});
    } else {
      b.subtract({a, a2});
    }
    return b.finish();
  };
  for (bool complement : {false, true})
    for (bool map : {false, true})
      forEachAsker<T>(build(complement, map), [&](auto ask, T) {
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(-0.5, 1.5), v(0.1, 0.3);
        std::bernoulli_distribution flip(0.5);
        int solid = 0;
        // Not grazing any face: at grazing incidence a few ulps of a face's
        // offset become more than the tolerance in t.
        for (int i = 0; i < 200; ++i) {
          Ray<T> r(u(rng), u(rng), -3, flip(rng) ? v(rng) : -v(rng), flip(rng) ? v(rng) : -v(rng), 1);
          solid += !ask(r.o, r.d, T(-100)).crossings.empty();
        }
        INFO("complement " << complement << " mapped " << map);
        CHECK(solid == 0);
      });
}
