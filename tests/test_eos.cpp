#define BOOST_TEST_MODULE eos
#include <boost/test/unit_test.hpp>

#include "vdwsph/eos.hpp"

#include <cmath>
#include <limits>

using vdw::VanDerWaals;

// Round-off of a handful of operations on O(1) numbers.
constexpr double kRoundoff = 1e-14;

BOOST_AUTO_TEST_CASE(pressure_splits_into_repulsive_and_cohesive) {
  const VanDerWaals eos; // paper's kB = 1, alpha = 2, beta = 1/2
  for (double rho : {0.01, 0.5, 1.3, 1.9})
    for (double T : {0.3, 0.64, 1.5}) {
      BOOST_TEST(eos.pressure(rho, T) == rho * T / (1 - 0.5 * rho) - 2 * rho * rho,
                 boost::test_tools::tolerance(kRoundoff));
      BOOST_TEST(eos.p_repulsive(rho, T) + eos.p_cohesive(rho) == eos.pressure(rho, T));
    }
}

BOOST_AUTO_TEST_CASE(temperature_inverts_internal_energy) {
  const VanDerWaals eos{1.3, 1.7, 0.4};
  for (double rho : {0.05, 1.0, 2.2})
    for (double T : {0.2, 0.9, 3.0})
      BOOST_TEST(eos.temperature(rho, eos.internal_energy(rho, T)) == T,
                 boost::test_tools::tolerance(kRoundoff * 10));
}

// c_T^2 = (dp/drho)_T by central differences; c_s^2 = (dp/drho)_s along T (1/rho - beta) = const.
// Tolerance: central-difference truncation (d^3p/drho^3 d^2/6 ~ 1e-9 for d = 1e-5) plus
// cancellation eps/d ~ 1e-11.
BOOST_AUTO_TEST_CASE(sound_speeds_are_the_pressure_derivatives) {
  const VanDerWaals eos{1.0, 2.0, 0.5};
  const double d = 1e-5;
  for (double rho : {0.1, 0.8, 1.5})
    for (double T : {0.5, 1.0}) {
      const double fd_T = (eos.pressure(rho + d, T) - eos.pressure(rho - d, T)) / (2 * d);
      BOOST_TEST(eos.c_isothermal_sq(rho, T) == fd_T, boost::test_tools::tolerance(1e-8));
      const double S = T * (1 / rho - eos.beta);
      auto T_s = [&](double r) { return S / (1 / r - eos.beta); };
      const double fd_s =
          (eos.pressure(rho + d, T_s(rho + d)) - eos.pressure(rho - d, T_s(rho - d))) / (2 * d);
      BOOST_TEST(eos.c_adiabatic_sq(rho, T) == fd_s, boost::test_tools::tolerance(1e-8));
    }
}

BOOST_AUTO_TEST_CASE(critical_point_of_the_paper) {
  const VanDerWaals eos;
  BOOST_TEST(eos.rho_critical() == 2.0 / 3.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(eos.T_critical() == 32.0 / 27.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(eos.p_critical() == 8.0 / 27.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(eos.pressure(eos.rho_critical(), eos.T_critical()) == eos.p_critical(),
             boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(std::abs(eos.c_isothermal_sq(eos.rho_critical(), eos.T_critical())) < kRoundoff);
}
