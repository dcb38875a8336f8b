#pragma once
// The stand-in closed loop of the two-site delay tests (1 DOF along x of W): on the master side an
// admittance (mass M, damping B) driven by the operator's force and the rendered contact force; on
// the remote side a position-controlled hand that follows the handle and touches a stiff wall.
// Position goes forward, force comes back; the network delays both ways.
#include <cstddef>
#include <vector>

namespace tp::two_sites {

struct LoopModel {
  double mass_kg = 3.0;               // M: tp-haptic-arm's default minimum mass (eq. 1)
  double damping_Ns_m = 160.0;        // B: admittance damping
  double wall_stiffness_N_m = 1000.0; // K: remote wall
  double wall_x_m = 0.0;              // wall surface at x = wall_x_m
  double push_N = 10.0;               // operator force while the loop settles
  double step_N = 2.0;                // added to the operator force at release (the disturbance)
};

// Force the remote hand at x_hand exerts on the wall [N] (>= 0: a unilateral spring).
double WallForce(const LoopModel& m, double x_hand);

// One semi-implicit Euler step of the admittance M a = f_operator - f_hand - B v: the handle renders
// -f_hand, the reaction of the remote environment (same convention as tp-haptic-arm).
void AdmittanceStep(const LoopModel& m, double f_operator, double f_hand, double dt, double* x,
                    double* v);

// Smallest damping B that keeps M s^2 + B s + K e^{-sT} stable: the Nyquist boundary of
// L(s) = K e^{-sT} / (s (M s + B)). At the phase crossover atan(w M / B) + w T = pi/2 the gain
// |L(jw)| = K / (w sqrt(w^2 M^2 + B^2)) is 1. Without mass B = 2 K T / pi. T = 0: returns 0.
double CriticalDamping(double mass_kg, double stiffness_N_m, double round_trip_s);

// Phase-crossover frequency w [rad/s] of L for the given B (see CriticalDamping).
double PhaseCrossover(double mass_kg, double damping_Ns_m, double round_trip_s);

// max - min of x[begin, end).
double PeakToPeak(const std::vector<double>& x, size_t begin, size_t end);

}  // namespace tp::two_sites
