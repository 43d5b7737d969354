#pragma once
// The derivative-free minimizer of the design's weight fits: the stage-uncertainty weight
// (uncertainty_weight.hpp) and the identified plant's additive bound (tools/identify).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace nanoservo::design::hinf {

// Plain Nelder–Mead (reflection 1, expansion 2, contraction 1/2, shrink 1/2), deterministic.
// Point: any type whose member x (std::vector<double>) holds the coordinates; f(Point) -> double,
// +inf where the point is outside the domain (a wall). The simplex starts at start and
// start + step along each axis; it stops when the values at the simplex's best and worst
// vertices agree to 1e-10 (relative) or after `iterations`.
template <class Point, class Objective>
Point nelder_mead(const Objective& f, Point start, double step, int iterations) {
  const std::size_t n = start.x.size();
  std::vector<Point> simplex(n + 1, start);
  for (std::size_t k = 0; k < n; ++k) simplex[k + 1].x[k] += step;
  std::vector<double> value(n + 1);
  for (std::size_t k = 0; k <= n; ++k) value[k] = f(simplex[k]);
  std::vector<std::size_t> order(n + 1);
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t k = 0; k <= n; ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return value[a] < value[b]; });
    const std::size_t best = order[0], worst = order[n], second = order[n - 1];
    if (std::abs(value[worst] - value[best]) < 1e-10 * (1.0 + std::abs(value[best]))) break;
    Point centroid = start;
    std::fill(centroid.x.begin(), centroid.x.end(), 0.0);
    for (std::size_t k = 0; k <= n; ++k)
      if (k != worst)
        for (std::size_t d = 0; d < n; ++d)
          centroid.x[d] += simplex[k].x[d] / static_cast<double>(n);
    const auto along = [&](double t) {
      Point p = centroid;
      for (std::size_t d = 0; d < n; ++d) p.x[d] += t * (centroid.x[d] - simplex[worst].x[d]);
      return p;
    };
    const Point reflected = along(1.0);
    const double fr = f(reflected);
    if (fr < value[best]) {
      const Point expanded = along(2.0);
      const double fe = f(expanded);
      if (fe < fr) {
        simplex[worst] = expanded;
        value[worst] = fe;
      } else {
        simplex[worst] = reflected;
        value[worst] = fr;
      }
    } else if (fr < value[second]) {
      simplex[worst] = reflected;
      value[worst] = fr;
    } else {
      const Point contracted = along(fr < value[worst] ? 0.5 : -0.5);
      const double fc = f(contracted);
      if (fc < std::min(fr, value[worst])) {
        simplex[worst] = contracted;
        value[worst] = fc;
      } else {
        for (std::size_t k = 0; k <= n; ++k) {
          if (k == best) continue;
          for (std::size_t d = 0; d < n; ++d)
            simplex[k].x[d] = simplex[best].x[d] + 0.5 * (simplex[k].x[d] - simplex[best].x[d]);
          value[k] = f(simplex[k]);
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k <= n; ++k)
    if (value[k] < value[best]) best = k;
  return simplex[best];
}

}  // namespace nanoservo::design::hinf
