#pragma once
// Closed-form shallow-water solutions used as test oracles (SWASHES: Delestre et al. 2013,
// IJNMF 72:269-300, arXiv:1110.0288). g is passed explicitly.
#include <cmath>

namespace sphswe::testing {

struct Stoker {
  double hl, hr, x0, g;
  double cm = 0, hm = 0, um = 0, shock_speed = 0;
  Stoker(double left, double right, double dam, double gravity) : hl(left), hr(right), x0(dam), g(gravity) {
    // Middle state: 2 (sqrt(g hl) - cm) = (hm - hr) sqrt(g (hm + hr) / (2 hm hr)), hm = cm^2 / g.
    auto f = [&](double c) {
      const double h = c * c / g;
      return 2 * (std::sqrt(g * hl) - c) - (h - hr) * std::sqrt(g * (h + hr) / (2 * h * hr));
    };
    double a = std::sqrt(g * hr), b = std::sqrt(g * hl);
    for (int k = 0; k < 200; ++k) {
      const double m = 0.5 * (a + b);
      (f(a) * f(m) <= 0 ? b : a) = m;
    }
    cm = 0.5 * (a + b);
    hm = cm * cm / g;
    um = 2 * (std::sqrt(g * hl) - cm);
    shock_speed = hm * um / (hm - hr);  // mass conservation across the bore
  }
  double depth(double x, double t) const {
    const double xa = x0 - t * std::sqrt(g * hl), xb = x0 + t * (2 * std::sqrt(g * hl) - 3 * cm);
    const double xc = x0 + t * shock_speed;
    if (x <= xa) return hl;
    if (x <= xb) return std::pow(2 * std::sqrt(g * hl) - (x - x0) / t, 2) / (9 * g);
    if (x <= xc) return hm;
    return hr;
  }
};

/// Ritter: dam break onto a dry bed.
struct Ritter {
  double hl, x0, g;
  double depth(double x, double t) const {
    const double c = std::sqrt(g * hl), xi = (x - x0) / t;
    if (xi <= -c) return hl;
    if (xi >= 2 * c) return 0;
    return std::pow(2 * c - xi, 2) / (9 * g);
  }
  double front(double t) const { return x0 + 2 * std::sqrt(g * hl) * t; }
};

/// Thacker's planar surface in a parabolic bowl, 1D: zb = h0 ((x - L/2)^2 / a^2 - 1).
struct Thacker1D {
  double a, h0, L, g;
  double omega() const { return std::sqrt(2 * g * h0) / a; }
  double depth(double x, double t) const {
    const double xr = x - L / 2 + 0.5 * std::cos(omega() * t);
    return std::max(0.0, h0 - h0 / (a * a) * xr * xr);
  }
  double velocity(double t) const { return 0.5 * omega() * std::sin(omega() * t); }
  /// Wet interval [left, right] at time t.
  double left_shore(double t) const { return L / 2 - 0.5 * std::cos(omega() * t) - a; }
  double right_shore(double t) const { return L / 2 - 0.5 * std::cos(omega() * t) + a; }
};

/// Thacker's radially symmetric paraboloid, 2D (SWASHES 4.2.2): bed zb = -h0 (1 - r^2 / a^2)
/// around the centre (xc, yc); water level and radial velocity in closed form.
struct Thacker2D {
  double a, r0, h0, xc, yc, g;
  double omega() const { return std::sqrt(8 * g * h0) / a; }
  double A() const { return (a * a - r0 * r0) / (a * a + r0 * r0); }
  double bed(double x, double y) const {
    const double r2 = (x - xc) * (x - xc) + (y - yc) * (y - yc);
    return -h0 * (1 - r2 / (a * a));
  }
  double level(double x, double y, double t) const {
    const double r2 = (x - xc) * (x - xc) + (y - yc) * (y - yc);
    const double q = 1 - A() * std::cos(omega() * t);
    return h0 * (std::sqrt(1 - A() * A()) / q - 1 - r2 / (a * a) * ((1 - A() * A()) / (q * q) - 1));
  }
  double depth(double x, double y, double t) const { return std::max(0.0, level(x, y, t) - bed(x, y)); }
  /// Radius of the shoreline at time t (where level = bed): r^2 = a^2 q / sqrt(1 - A^2).
  double shore_radius(double t) const {
    const double q = 1 - A() * std::cos(omega() * t);
    return a * std::sqrt(q / std::sqrt(1 - A() * A()));
  }
  double period() const { return 2 * 3.14159265358979323846 / omega(); }
};

/// Steady flow over Goutal & Maurel's bump (SWASHES 3.1.1-3.1.3): zb = 0.2 - 0.05 (x - 10)^2 on
/// 8 < x < 12 m, discharge q per unit width. Depths from Bernoulli, q^2 / (2 g d^2) + d + zb = E,
/// and mass; the branch (subcritical / supercritical) and E depend on the regime:
///   subcritical:   E from the outlet depth, the subcritical root everywhere;
///   transcritical: critical depth at the crest (E = 1.5 d_c + 0.2), subcritical upstream,
///                  supercritical downstream;
///   jump:          as transcritical up to a hydraulic jump at x_jump, where the supercritical
///                  depth's conjugate (Belanger, from Rankine-Hugoniot) equals the subcritical
///                  depth for the outlet's energy; subcritical from there on.
struct BumpSteadyFlow {
  enum class Regime { subcritical, transcritical, jump };
  Regime regime;
  double q, d_out, g;
  double critical = 0, E_up = 0, E_down = 0, x_jump = 1e30;
  static double bed(double x) { return x > 8 && x < 12 ? 0.2 - 0.05 * (x - 10) * (x - 10) : 0.0; }
  BumpSteadyFlow(Regime r, double discharge, double outlet_depth, double gravity)
      : regime(r), q(discharge), d_out(outlet_depth), g(gravity) {
    critical = std::cbrt(q * q / g);
    E_down = d_out + q * q / (2 * g * d_out * d_out);
    E_up = regime == Regime::subcritical ? E_down : 1.5 * critical + 0.2;
    if (regime == Regime::jump) {
      // The jump lies where conjugate(supercritical, E_up) meets subcritical(E_down).
      const auto mismatch = [&](double x) { return conjugate(root(E_up, x, false)) - root(E_down, x, true); };
      double a = 10, b = 25;
      for (double x = 10; x <= 25; x += 0.01)
        if (has_root(E_down, x)) {
          a = x;
          break;
        }
      for (int k = 0; k < 200; ++k) {
        const double m = 0.5 * (a + b);
        (mismatch(a) * mismatch(m) <= 0 ? b : a) = m;
      }
      x_jump = 0.5 * (a + b);
    }
  }
  bool has_root(double E, double x) const {
    return critical + q * q / (2 * g * critical * critical) <= E - bed(x) + 1e-12;
  }
  /// Root of d + q^2 / (2 g d^2) = E - zb(x) on the sub- or supercritical branch (d_c if none).
  double root(double E, double x, bool subcritical) const {
    const auto f = [&](double d) { return d + q * q / (2 * g * d * d) - (E - bed(x)); };
    if (f(critical) >= 0) return critical;
    double a = subcritical ? critical : 1e-9, b = subcritical ? 100.0 : critical;
    for (int k = 0; k < 200; ++k) {
      const double m = 0.5 * (a + b);
      (f(a) * f(m) <= 0 ? b : a) = m;
    }
    return 0.5 * (a + b);
  }
  double conjugate(double d1) const {
    const double froude = q / (d1 * std::sqrt(g * d1));
    return 0.5 * d1 * (std::sqrt(1 + 8 * froude * froude) - 1);
  }
  double depth(double x) const {
    switch (regime) {
      case Regime::subcritical: return root(E_down, x, true);
      case Regime::transcritical: return root(E_up, x, x < 10);
      case Regime::jump: return x < x_jump ? root(E_up, x, x < 10) : root(E_down, x, true);
    }
    return 0;
  }
};

/// Manning's normal depth in a trapezoidal channel (bottom width b, banks z horizontal per
/// vertical): Q = A R^(2/3) S^(1/2) / n, A = (b + z d) d, P = b + 2 d sqrt(1 + z^2).
inline double normal_depth_trapezoid(double Q, double b, double z, double n, double S) {
  const auto discharge = [&](double d) {
    const double A = (b + z * d) * d, P = b + 2 * d * std::sqrt(1 + z * z);
    return A * std::pow(A / P, 2.0 / 3.0) * std::sqrt(S) / n;
  };
  double lo = 0, hi = 100;
  for (int k = 0; k < 200; ++k) {
    const double m = 0.5 * (lo + hi);
    (discharge(m) < Q ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sphswe::testing
