#pragma once
// SPH kernels in 3D, Dehnen & Aly (2012) table 1, as docs/physics.md section 1.3 gives them.
// Convention: W(r, h) = C / H^3 w(q), q = r / H, H = gamma h is the compact support radius and h is
// twice the kernel's per-axis standard deviation. Coefficients are data: constexpr on the type.
#include <algorithm>
#include <numbers>
#include <string_view>

namespace arena::kernels {

// Value and radial derivative at one separation, with the h-derivative the h solver needs.
struct KernelValue {
  double w;      // W(r, h)
  double dw_dr;  // dW/dr at fixed h (<= 0)
  double dw_dh;  // dW/dh at fixed r = -(3 W + r dW/dr) / h
};

struct CubicSpline {
  static constexpr std::string_view name = "cubic-spline";
  static constexpr double gamma = 1.8257418583505538;  // sqrt(10/3)
  static constexpr double norm = 16.0 / std::numbers::pi;
  static constexpr double w0 = 0.5;
  static constexpr double w(double q) {
    const double a = 1.0 - q;
    const double b = 0.5 - q;
    return a * a * a - (b > 0.0 ? 4.0 * b * b * b : 0.0);
  }
  static constexpr double dw(double q) {
    const double a = 1.0 - q;
    const double b = 0.5 - q;
    return -3.0 * a * a + (b > 0.0 ? 12.0 * b * b : 0.0);
  }
};

struct QuinticSpline {
  static constexpr std::string_view name = "quintic-spline";
  static constexpr double gamma = 2.1957751641341996;  // sqrt(135/28)
  static constexpr double norm = 2187.0 / (40.0 * std::numbers::pi);
  static constexpr double w0 = 66.0 / 243.0;
  static constexpr double w(double q) {
    const double a = 1.0 - q, b = 2.0 / 3.0 - q, c = 1.0 / 3.0 - q;
    double value = a * a * a * a * a;
    if (b > 0.0) value -= 6.0 * b * b * b * b * b;
    if (c > 0.0) value += 15.0 * c * c * c * c * c;
    return value;
  }
  static constexpr double dw(double q) {
    const double a = 1.0 - q, b = 2.0 / 3.0 - q, c = 1.0 / 3.0 - q;
    double value = -5.0 * a * a * a * a;
    if (b > 0.0) value += 30.0 * b * b * b * b;
    if (c > 0.0) value -= 75.0 * c * c * c * c;
    return value;
  }
};

struct WendlandC2 {
  static constexpr std::string_view name = "wendland-c2";
  static constexpr double gamma = 1.9364916731037085;  // sqrt(15/4)
  static constexpr double norm = 21.0 / (2.0 * std::numbers::pi);
  static constexpr double w0 = 1.0;
  static constexpr double w(double q) {
    const double a = 1.0 - q;
    const double a2 = a * a;
    return a2 * a2 * (1.0 + 4.0 * q);
  }
  static constexpr double dw(double q) {
    const double a = 1.0 - q;
    return -20.0 * q * a * a * a;
  }
};

template <class K>
concept Kernel = requires(double q) {
  { K::w(q) } -> std::convertible_to<double>;
  { K::dw(q) } -> std::convertible_to<double>;
  K::gamma;
  K::norm;
  K::w0;
  K::name;
};

// W, dW/dr and dW/dh at separation r for smoothing length h (inverse passed to save divisions).
// Rounding is clamped as SWIFT does: w >= 0, w' <= 0.
template <Kernel K>
inline KernelValue evaluate(double r, double h_inv) {
  const double H_inv = h_inv / K::gamma;
  const double q = r * H_inv;
  if (q >= 1.0) return {0.0, 0.0, 0.0};
  const double H_inv3 = H_inv * H_inv * H_inv;
  const double w = K::norm * H_inv3 * std::max(K::w(q), 0.0);
  const double dw_dr = K::norm * H_inv3 * H_inv * std::min(K::dw(q), 0.0);
  return {w, dw_dr, -(3.0 * w + r * dw_dr) * h_inv};
}

// The self contribution W(0, h).
template <Kernel K>
constexpr double self_value(double h_inv) {
  const double H_inv = h_inv / K::gamma;
  return K::norm * K::w0 * H_inv * H_inv * H_inv;
}

// Equivalent neighbour number N_ngb = (4 pi / 3) (gamma eta)^3 (docs/physics.md 1.4).
template <Kernel K>
constexpr double neighbour_number(double eta) {
  const double x = K::gamma * eta;
  return 4.0 * std::numbers::pi / 3.0 * x * x * x;
}

}  // namespace arena::kernels
