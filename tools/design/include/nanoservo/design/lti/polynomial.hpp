#pragma once
// Real-coefficient polynomials.
//
// ORDERING: coefficients are stored in ASCENDING powers: coefficients()[k] multiplies x^k.
// The paper (and MATLAB/Octave) print polynomials in descending powers; use from_descending()
// and descending() at those boundaries. Leading (highest-power) exact zeros are trimmed, so
// degree() is the index of the last stored coefficient; the zero polynomial has degree -1.
#include <complex>
#include <vector>

namespace nanoservo::design::lti {

using Complex = std::complex<double>;
using ComplexVector = std::vector<Complex>;

class Polynomial {
 public:
  Polynomial() = default;  // the zero polynomial
  explicit Polynomial(std::vector<double> ascending);

  static Polynomial from_ascending(std::vector<double> ascending);
  static Polynomial from_descending(const std::vector<double>& descending);
  static Polynomial constant(double value);
  // coefficient * x^power
  static Polynomial monomial(int power, double coefficient = 1.0);
  // leading * prod(x - r). Complex roots must come in conjugate pairs (matched within a
  // relative tolerance of 1e-9); roots with |Im| <= 1e-12 |r| count as real. The result is
  // built from real linear and quadratic factors, so its coefficients are exactly real.
  static Polynomial from_roots(const ComplexVector& roots, double leading = 1.0);

  [[nodiscard]] const std::vector<double>& coefficients() const { return coefficients_; }
  [[nodiscard]] std::vector<double> descending() const;
  [[nodiscard]] int degree() const { return static_cast<int>(coefficients_.size()) - 1; }
  [[nodiscard]] bool is_zero() const { return coefficients_.empty(); }
  // Coefficient of x^power; zero beyond the degree.
  [[nodiscard]] double coefficient(int power) const;
  [[nodiscard]] double leading_coefficient() const;
  // Number of zero roots at the origin (lowest power with a non-zero coefficient).
  [[nodiscard]] int lowest_power() const;

  [[nodiscard]] double evaluate(double x) const;
  [[nodiscard]] Complex evaluate(Complex x) const;  // Horner
  [[nodiscard]] Polynomial derivative() const;

  // Roots: eigenvalues of the balanced companion matrix, then Newton polishing on the
  // polynomial itself (a step is only taken when it reduces |p| and stays well inside the
  // distance to the nearest other root, so clustered roots never collapse onto each other).
  // Exact zero roots (lowest_power()) are returned exactly. Complex roots are returned as
  // exact conjugate pairs.
  // ACCURACY: simple, well separated roots are accurate to a few ulps of the polynomial's
  // conditioning. A root of multiplicity m is only determined to about eps^(1/m) relative:
  // a double root at z = 1 - 2.5e-7 (W1's poles at 20 kHz, tools/design/README.md, "Word length")
  // comes out with an error of order 1e-8, i.e. several percent of its distance to 1. Never recover
  // near-unit-circle discrete poles from a z-polynomial; map continuous poles with exp(pT) instead.
  [[nodiscard]] ComplexVector roots() const;

  // Drop leading coefficients with |c| <= relative_tolerance * max|c|.
  [[nodiscard]] Polynomial trimmed(double relative_tolerance) const;
  // p(1/x) * x^length_minus_one: coefficient order reversed after padding to `length`
  // coefficients (length >= degree()+1).
  [[nodiscard]] Polynomial reversed(int length) const;
  [[nodiscard]] double max_abs_coefficient() const;

  Polynomial& operator+=(const Polynomial& other);
  Polynomial& operator-=(const Polynomial& other);
  Polynomial& operator*=(const Polynomial& other);
  Polynomial& operator*=(double scalar);
  Polynomial& operator/=(double scalar);

  friend bool operator==(const Polynomial&, const Polynomial&) = default;

 private:
  void trim_exact_zeros();
  std::vector<double> coefficients_;
};

Polynomial operator+(Polynomial a, const Polynomial& b);
Polynomial operator-(Polynomial a, const Polynomial& b);
Polynomial operator-(Polynomial a);
Polynomial operator*(const Polynomial& a, const Polynomial& b);
Polynomial operator*(Polynomial a, double scalar);
Polynomial operator*(double scalar, Polynomial a);
Polynomial operator/(Polynomial a, double scalar);

// Split roots into (real roots, complex roots with Im > 0), with the pairing check of
// from_roots(). Throws std::invalid_argument when a complex root has no conjugate partner.
struct RealAndPairedRoots {
  std::vector<double> real;
  ComplexVector upper;  // one representative per conjugate pair, Im > 0
};
RealAndPairedRoots split_conjugate_pairs(const ComplexVector& roots);

}  // namespace nanoservo::design::lti
