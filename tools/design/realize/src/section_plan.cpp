#include "nanoservo/design/realize/section_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace nanoservo::design::realize {
namespace {

// Rule 4 of plan_sections: pole-free sections first, then decreasing distance to the circle.
void order_by_circle_distance(std::vector<SectionPlan>& sections) {
  std::stable_sort(sections.begin(), sections.end(),
                   [](const SectionPlan& a, const SectionPlan& b) {
                     return unit_circle_distance(a) > unit_circle_distance(b);
                   });
}

constexpr double kRealTolerance = 1e-12;
constexpr double kConjugateTolerance = 1e-9;

[[noreturn]] void fail(const char* block, const std::string& what) {
  throw std::invalid_argument(std::string("block ") + block + ": " + what);
}

bool finite(Complex c) {
  return std::isfinite(c.real()) && std::isfinite(c.imag());
}

// Exact conjugate pairs (upper first, then its conjugate), real roots with Im = 0; roots at the
// origin are counted in `origin` and dropped.
std::vector<Complex> clean_roots(const std::vector<Complex>& roots, const char* block,
                                 const char* what, int& origin) {
  std::vector<Complex> real;
  std::vector<Complex> upper;
  std::vector<Complex> lower;
  for (Complex r : roots) {
    if (!finite(r)) fail(block, std::string("non-finite ") + what);
    if (r == Complex(0.0, 0.0)) {
      ++origin;
    } else if (std::abs(r.imag()) <= kRealTolerance * std::max(1.0, std::abs(r))) {
      real.emplace_back(r.real(), 0.0);
    } else if (r.imag() > 0.0) {
      upper.push_back(r);
    } else {
      lower.push_back(r);
    }
  }
  if (upper.size() != lower.size()) fail(block, std::string(what) + " without conjugate partner");
  std::vector<Complex> out;
  std::vector<bool> used(lower.size(), false);
  for (Complex u : upper) {
    std::size_t best = lower.size();
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < lower.size(); ++i) {
      const double d = std::abs(lower[i] - std::conj(u));
      if (!used[i] && d < best_distance) {
        best = i;
        best_distance = d;
      }
    }
    if (best == lower.size() || best_distance > kConjugateTolerance * std::max(1.0, std::abs(u))) {
      fail(block, std::string(what) + " without conjugate partner");
    }
    used[best] = true;
    const Complex pair = 0.5 * (u + std::conj(lower[best]));
    out.push_back(pair);
    out.push_back(std::conj(pair));
  }
  out.insert(out.end(), real.begin(), real.end());
  return out;
}

double pole_distance(Complex p) {
  return 1.0 - std::abs(p);
}

// A group of poles (conjugate pair, real pair or single real) waiting for zeros.
struct PoleGroup {
  std::vector<Complex> poles;
  bool internal_model = false;
  double distance() const {
    double d = 1.0;
    for (Complex p : poles) d = std::min(d, pole_distance(p));
    return d;
  }
};

double distance_to_group(Complex zero, const PoleGroup& group) {
  double d = std::numeric_limits<double>::infinity();
  for (Complex p : group.poles) d = std::min(d, std::abs(zero - p));
  return d;
}

// 1 − q e^{-jω} without cancellation for q near 1 and small ω.
Complex factor_at(Complex root, double omega) {
  const double half = std::sin(0.5 * omega);
  const Complex one_minus_e(2.0 * half * half, std::sin(omega));  // 1 − e^{-jω}
  return (Complex(1.0, 0.0) - root) + root * one_minus_e;
}

// k·Π(1 − q z^-1)/Π(1 − p z^-1)·z^-d at z = e^{jω}: the form both SectionPlan and CleanZpk hold.
Complex evaluate_roots(double gain, const std::vector<Complex>& zeros,
                       const std::vector<Complex>& poles, int delays, double omega) {
  Complex h(gain, 0.0);
  for (Complex q : zeros) h *= factor_at(q, omega);
  for (Complex p : poles) h /= factor_at(p, omega);
  if (delays != 0) h *= std::polar(1.0, -omega * delays);
  return h;
}

}  // namespace

CleanZpk clean_zpk(const lti::ZeroPoleGain& zpk, const char* block) {
  if (!(zpk.sample_time > 0.0)) fail(block, "model is not discrete");
  if (!std::isfinite(zpk.gain)) fail(block, "non-finite gain");
  if (zpk.poles.size() < zpk.zeros.size()) fail(block, "improper (more zeros than poles)");
  CleanZpk out;
  out.gain = zpk.gain;
  int origin_zeros = 0;
  int origin_poles = 0;
  out.zeros = clean_roots(zpk.zeros, block, "zero", origin_zeros);
  out.poles = clean_roots(zpk.poles, block, "pole", origin_poles);
  out.delay = static_cast<int>(zpk.poles.size()) - static_cast<int>(zpk.zeros.size());
  for (Complex& q : out.zeros) {
    const double r = std::abs(q);
    if (q.imag() != 0.0 && std::abs(r - 1.0) <= kUnitCircleTolerance) q /= r;
  }
  for (Complex& p : out.poles) {
    const double r = std::abs(p);
    if (r > 1.0 + kUnitCircleTolerance) fail(block, "pole outside the unit circle");
    if (p.imag() != 0.0 && std::abs(r - 1.0) <= kUnitCircleTolerance) p /= r;  // snap |p| = 1
  }
  return out;
}

BlockPlan plan_sections(const CleanZpk& zpk, int max_sections) {
  // 1. Pole groups.
  std::vector<PoleGroup> groups;
  std::vector<Complex> real_poles;
  for (std::size_t i = 0; i < zpk.poles.size(); ++i) {
    const Complex p = zpk.poles[i];
    if (p.imag() > 0.0) {
      PoleGroup g;
      g.poles = {p, std::conj(p)};
      g.internal_model = std::abs(std::abs(p) - 1.0) <= kUnitCircleTolerance;
      groups.push_back(g);
    } else if (p.imag() == 0.0) {
      real_poles.push_back(p);
    }
  }
  std::stable_sort(real_poles.begin(), real_poles.end(),
                   [](Complex a, Complex b) { return pole_distance(a) < pole_distance(b); });
  for (std::size_t i = 0; i < real_poles.size(); i += 2) {
    PoleGroup g;
    g.poles.push_back(real_poles[i]);
    if (i + 1 < real_poles.size()) g.poles.push_back(real_poles[i + 1]);
    groups.push_back(g);
  }
  // 2. Zeros to the groups, closest-to-the-circle group first.
  std::vector<std::size_t> visit(groups.size());
  for (std::size_t i = 0; i < visit.size(); ++i) visit[i] = i;
  std::stable_sort(visit.begin(), visit.end(), [&](std::size_t a, std::size_t b) {
    return groups[a].distance() < groups[b].distance();
  });
  std::vector<Complex> zeros = zpk.zeros;
  std::vector<bool> used(zeros.size(), false);
  auto nearest_unused = [&](const PoleGroup& g, bool real_only) {
    std::size_t best = zeros.size();
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < zeros.size(); ++i) {
      if (used[i] || zeros[i].imag() < 0.0) continue;  // a complex zero is found by its upper half
      if (real_only && zeros[i].imag() != 0.0) continue;
      const double d = distance_to_group(zeros[i], g);
      if (d < best_distance) {
        best = i;
        best_distance = d;
      }
    }
    return best;
  };
  auto take = [&](std::size_t i, std::vector<Complex>& into) {
    used[i] = true;
    into.push_back(zeros[i]);
    if (zeros[i].imag() > 0.0) {  // its conjugate follows it in clean_roots order
      used[i + 1] = true;
      into.push_back(zeros[i + 1]);
    }
  };
  std::vector<SectionPlan> sections(groups.size());
  for (std::size_t gi : visit) {
    SectionPlan& s = sections[gi];
    s.poles = groups[gi].poles;
    s.internal_model = groups[gi].internal_model;
    const std::size_t first = nearest_unused(groups[gi], false);
    if (first == zeros.size()) continue;
    if (zeros[first].imag() > 0.0 || groups[gi].poles.size() == 2) {
      take(first, s.zeros);
      if (s.zeros.size() == 1 && groups[gi].poles.size() == 2) {
        const std::size_t second = nearest_unused(groups[gi], true);
        if (second != zeros.size()) take(second, s.zeros);
      }
    } else {
      take(first, s.zeros);  // single real pole, single real zero
    }
  }
  // 3. Left-over zeros: pole-free sections (pairs of the same kind).
  std::vector<Complex> left;
  for (std::size_t i = 0; i < zeros.size(); ++i) {
    if (!used[i]) left.push_back(zeros[i]);
  }
  std::vector<SectionPlan> fir;
  for (std::size_t i = 0; i < left.size();) {
    SectionPlan s;
    if (left[i].imag() != 0.0) {
      s.zeros = {left[i], left[i + 1]};
      i += 2;
    } else {
      s.zeros.push_back(left[i]);
      ++i;
      if (i < left.size() && left[i].imag() == 0.0) {
        s.zeros.push_back(left[i]);
        ++i;
      }
    }
    fir.push_back(s);
  }
  sections.insert(sections.begin(), fir.begin(), fir.end());
  // 4. Order: pole-free first, then decreasing distance to the unit circle.
  order_by_circle_distance(sections);
  // Delays fill free numerator slots from the front.
  int delays = zpk.delay;
  for (SectionPlan& s : sections) {
    while (delays > 0 && s.zeros.size() + static_cast<std::size_t>(s.delays) < 2) {
      ++s.delays;
      --delays;
    }
  }
  while (delays > 0) {
    SectionPlan s;
    s.delays = std::min(delays, 2);
    delays -= s.delays;
    sections.insert(sections.begin(), s);
  }
  if (sections.empty()) sections.emplace_back();  // a pure gain
  sections.front().gain = zpk.gain;
  if (static_cast<int>(sections.size()) > max_sections) {
    throw std::invalid_argument("needs " + std::to_string(sections.size()) +
                                " sections, more than the " + std::to_string(max_sections) +
                                " the firmware holds");
  }
  BlockPlan plan;
  plan.sections = std::move(sections);
  return plan;
}

void split_section(BlockPlan& plan, std::size_t index) {
  SectionPlan s = plan.sections.at(index);
  if (s.poles.size() != 2 || s.poles[0].imag() != 0.0) {
    throw std::logic_error("split_section: needs two real poles");
  }
  SectionPlan first;
  SectionPlan second;
  // The pole farther from the circle goes first (ordering rule 4).
  if (pole_distance(s.poles[0]) < pole_distance(s.poles[1])) std::swap(s.poles[0], s.poles[1]);
  first.poles = {s.poles[0]};
  second.poles = {s.poles[1]};
  first.gain = s.gain;
  std::vector<Complex> zeros = s.zeros;
  // Each pole takes the zero nearest to it (zeros are real here unless a complex pair came
  // with the real poles; a complex pair cannot be split, so it stays with one of them).
  if (zeros.size() == 2 && zeros[0].imag() != 0.0) {
    second.zeros = zeros;
    first.delays = s.delays;
  } else {
    if (zeros.size() == 2 &&
        std::abs(zeros[0] - second.poles[0]) < std::abs(zeros[1] - second.poles[0])) {
      std::swap(zeros[0], zeros[1]);
    }
    // zeros[1] (if any) is the one nearest to the second pole.
    if (zeros.size() == 2) {
      first.zeros = {zeros[0]};
      second.zeros = {zeros[1]};
    } else if (zeros.size() == 1) {
      second.zeros = {zeros[0]};
    }
    int delays = s.delays;
    for (SectionPlan* t : {&first, &second}) {
      while (delays > 0 && t->zeros.size() + static_cast<std::size_t>(t->delays) < 2) {
        ++t->delays;
        --delays;
      }
    }
  }
  plan.sections[index] = second;
  plan.sections.insert(plan.sections.begin() + static_cast<std::ptrdiff_t>(index), first);
}

bool pair_apart(BlockPlan& plan, std::size_t index) {
  SectionPlan& near = plan.sections.at(index);
  if (near.poles.size() != 2 || near.poles[0].imag() != 0.0 || near.poles[1].imag() != 0.0) {
    return false;
  }
  // The real pole farthest from the circle, in another section.
  std::size_t partner = plan.sections.size();
  std::size_t slot = 0;
  double farthest = pole_distance(near.poles[0]);
  for (std::size_t j = 0; j < plan.sections.size(); ++j) {
    if (j == index) continue;
    const std::vector<Complex>& poles = plan.sections[j].poles;
    for (std::size_t k = 0; k < poles.size(); ++k) {
      if (poles[k].imag() == 0.0 && pole_distance(poles[k]) > farthest) {
        farthest = pole_distance(poles[k]);
        partner = j;
        slot = k;
      }
    }
  }
  if (partner == plan.sections.size()) return false;
  // The pole nearer the circle moves; zeros and delays stay with their sections.
  const std::size_t moving = pole_distance(near.poles[0]) < pole_distance(near.poles[1]) ? 0 : 1;
  std::swap(near.poles[moving], plan.sections[partner].poles[slot]);
  // Order again (rule 4) and keep the block gain in the front section, as plan_sections does.
  double gain = 1.0;
  for (const SectionPlan& t : plan.sections) gain *= t.gain;
  order_by_circle_distance(plan.sections);
  for (SectionPlan& t : plan.sections) t.gain = 1.0;
  plan.sections.front().gain = gain;
  return true;
}

double unit_circle_distance(const SectionPlan& section) {
  double d = 1.0;
  for (Complex p : section.poles) d = std::min(d, pole_distance(p));
  return d;
}

Complex evaluate(const SectionPlan& section, double omega) {
  return evaluate_roots(section.gain, section.zeros, section.poles, section.delays, omega);
}

Complex evaluate(const BlockPlan& plan, double omega) {
  Complex h(1.0, 0.0);
  for (const SectionPlan& s : plan.sections) h *= evaluate(s, omega);
  return h;
}

Complex evaluate(const CleanZpk& zpk, double omega) {
  return evaluate_roots(zpk.gain, zpk.zeros, zpk.poles, zpk.delay, omega);
}

}  // namespace nanoservo::design::realize
