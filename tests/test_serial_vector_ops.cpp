// The compiled serial-vector operations (serial_vector_ops.hpp) against SUNDIALS' own serial
// vector: every operation must give the same bits, since the integrators' trajectories are
// claimed unchanged by them. Tolerance: none (bitwise), because each operation is meant to do
// the same floating-point operations in the same order as SUNDIALS' loop.
#define BOOST_TEST_MODULE serial_vector_ops
#include <boost/test/data/test_case.hpp>
#include <boost/test/unit_test.hpp>

#include "vdwsph/integrators/serial_vector_ops.hpp"
#include "vdwsph/integrators/sundials_support.hpp"

#include <algorithm>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace vdw;

// A named namespace: the data test cases are templates, which may not hold types of an unnamed
// one (-Wsubobject-linkage).
namespace serial_ops_test {

// An odd length exercises the loops' remainders after their vector lanes; the long one is split
// among the OpenMP threads (serial_vector_ops.cpp, parallel_length = 2^15).
constexpr long short_length = 1003;
constexpr long long_length = 40009;

struct Vectors {
  long length;
  SundialsContext ctx;
  SerialVector ours_x{length, ctx}, ours_y{length, ctx}, ours_z{length, ctx};
  N_Vector lib_x = N_VNew_Serial(length, ctx.get());
  N_Vector lib_y = N_VNew_Serial(length, ctx.get());
  N_Vector lib_z = N_VNew_Serial(length, ctx.get());

  explicit Vectors(long n) : length(n) {
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (long i = 0; i < length; ++i) {
      // Exact zeros and signed values, as a state and its corrections have.
      // Equal and opposite pairs make x - y and x + y exact zeros, whose sign tells the
      // expression forms apart.
      const double x = i % 17 == 0 ? 0.0 : u(gen);
      const double y = i % 23 == 0 ? -0.0 : i % 5 == 0 ? x : i % 7 == 0 ? -x : u(gen);
      ours_x.data()[i] = NV_Ith_S(lib_x, i) = x;
      ours_y.data()[i] = NV_Ith_S(lib_y, i) = y;
    }
    reset_z();
  }
  ~Vectors() {
    for (N_Vector v : {lib_x, lib_y, lib_z})
      N_VDestroy_Serial(v);
  }
  void reset_z() {
    for (long i = 0; i < length; ++i)
      ours_z.data()[i] = NV_Ith_S(lib_z, i) = 0.5 + i;
  }
  static bool same(N_Vector a, N_Vector b) {
    return NV_LENGTH_S(a) == NV_LENGTH_S(b) &&
           std::memcmp(NV_DATA_S(a), NV_DATA_S(b), sizeof(double) * NV_LENGTH_S(a)) == 0;
  }
  static bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
};

// At least two threads, so that the long vectors take the split loops on any machine.
struct TwoThreads {
  TwoThreads() {
#ifdef _OPENMP
    omp_set_num_threads(std::max(2, omp_get_max_threads()));
#endif
  }
};
BOOST_TEST_GLOBAL_FIXTURE(TwoThreads);

} // namespace serial_ops_test

using serial_ops_test::long_length;
using serial_ops_test::short_length;
using serial_ops_test::Vectors;

BOOST_AUTO_TEST_CASE(ops_are_installed_and_copied_to_clones) {
  SundialsContext ctx;
  SerialVector v(10, ctx);
  BOOST_TEST((v.get()->ops->nvlinearsum != N_VLinearSum_Serial));
  N_Vector c = N_VClone(v.get());
  BOOST_TEST((c->ops->nvlinearsum == v.get()->ops->nvlinearsum));
  BOOST_TEST((c->ops->nvwrmsnorm == v.get()->ops->nvwrmsnorm));
  N_VDestroy(c);
}

BOOST_DATA_TEST_CASE(linear_sum_matches_every_special_case,
                     boost::unit_test::data::make({short_length, long_length}), length) {
  Vectors v(length);
  // SUNDIALS' N_VLinearSum_Serial branches on a, b = +-1, a = b, a = -b and on z aliasing x
  // or y; every branch is visited here.
  const std::vector<std::pair<double, double>> coefficients = {
      {1.0, 1.0},  {1.0, -1.0}, {-1.0, 1.0}, {-1.0, -1.0}, {0.3, 0.3},
      {0.3, -0.3}, {1.0, 0.7},  {0.7, 1.0},  {-1.0, 0.7},  {0.7, -1.0},
      {0.3, 0.7},  {0.0, 0.5},  {0.5, 0.0},  {0.0, 0.0},   {-2.5, 1e-7}};
  for (const auto &[a, b] : coefficients) {
    v.reset_z();
    N_VLinearSum(a, v.ours_x.get(), b, v.ours_y.get(), v.ours_z.get());
    N_VLinearSum_Serial(a, v.lib_x, b, v.lib_y, v.lib_z);
    BOOST_TEST(Vectors::same(v.ours_z.get(), v.lib_z), "z = a x + b y, a = " << a << ", b = " << b);
    // In place: z = y and z = x (copies, so that x and y stay the inputs of the next case).
    for (const bool into_y : {true, false}) {
      SerialVector w(length, v.ctx);
      N_Vector lw = N_VNew_Serial(length, v.ctx.get());
      N_Vector src_ours = into_y ? v.ours_y.get() : v.ours_x.get();
      N_Vector src_lib = into_y ? v.lib_y : v.lib_x;
      std::memcpy(w.data(), NV_DATA_S(src_ours), sizeof(double) * length);
      std::memcpy(NV_DATA_S(lw), NV_DATA_S(src_lib), sizeof(double) * length);
      if (into_y) {
        N_VLinearSum(a, v.ours_x.get(), b, w.get(), w.get());
        N_VLinearSum_Serial(a, v.lib_x, b, lw, lw);
      } else {
        N_VLinearSum(a, w.get(), b, v.ours_y.get(), w.get());
        N_VLinearSum_Serial(a, lw, b, v.lib_y, lw);
      }
      BOOST_TEST(Vectors::same(w.get(), lw),
                 "in place (z = " << (into_y ? "y" : "x") << "), a = " << a << ", b = " << b);
      N_VDestroy_Serial(lw);
    }
  }
}

BOOST_DATA_TEST_CASE(elementwise_operations_match,
                     boost::unit_test::data::make({short_length, long_length}), length) {
  Vectors v(length);
  auto check = [&](const char *name, auto ours, auto lib) {
    v.reset_z();
    ours();
    lib();
    BOOST_TEST(Vectors::same(v.ours_z.get(), v.lib_z), name);
  };
  for (const double c : {1.0, -1.0, 0.37}) {
    check(
        "scale", [&] { N_VScale(c, v.ours_x.get(), v.ours_z.get()); },
        [&] { N_VScale_Serial(c, v.lib_x, v.lib_z); });
    check(
        "const", [&] { N_VConst(c, v.ours_z.get()); }, [&] { N_VConst_Serial(c, v.lib_z); });
    check(
        "add const", [&] { N_VAddConst(v.ours_x.get(), c, v.ours_z.get()); },
        [&] { N_VAddConst_Serial(v.lib_x, c, v.lib_z); });
  }
  check(
      "prod", [&] { N_VProd(v.ours_x.get(), v.ours_y.get(), v.ours_z.get()); },
      [&] { N_VProd_Serial(v.lib_x, v.lib_y, v.lib_z); });
  check(
      "div", [&] { N_VDiv(v.ours_x.get(), v.ours_y.get(), v.ours_z.get()); },
      [&] { N_VDiv_Serial(v.lib_x, v.lib_y, v.lib_z); });
  check(
      "abs", [&] { N_VAbs(v.ours_y.get(), v.ours_z.get()); },
      [&] { N_VAbs_Serial(v.lib_y, v.lib_z); });
  check(
      "inv", [&] { N_VInv(v.ours_y.get(), v.ours_z.get()); },
      [&] { N_VInv_Serial(v.lib_y, v.lib_z); });
  // In place, as CVODE's error weights are computed (N_VScale and N_VInv with z = x).
  check(
      "scale in place", [&] { N_VScale(0.37, v.ours_z.get(), v.ours_z.get()); },
      [&] { N_VScale_Serial(0.37, v.lib_z, v.lib_z); });
}

BOOST_DATA_TEST_CASE(reductions_match, boost::unit_test::data::make({short_length, long_length}),
                     length) {
  Vectors v(length);
  N_Vector ox = v.ours_x.get(), oy = v.ours_y.get();
  BOOST_TEST(Vectors::same(N_VWrmsNorm(ox, oy), N_VWrmsNorm_Serial(v.lib_x, v.lib_y)));
  BOOST_TEST(Vectors::same(N_VWL2Norm(ox, oy), N_VWL2Norm_Serial(v.lib_x, v.lib_y)));
  BOOST_TEST(Vectors::same(N_VWSqrSumLocal(ox, oy), N_VWSqrSumLocal_Serial(v.lib_x, v.lib_y)));
  BOOST_TEST(Vectors::same(N_VDotProd(ox, oy), N_VDotProd_Serial(v.lib_x, v.lib_y)));
  BOOST_TEST(Vectors::same(N_VMaxNorm(ox), N_VMaxNorm_Serial(v.lib_x)));
  BOOST_TEST(Vectors::same(N_VMin(oy), N_VMin_Serial(v.lib_y)));
  BOOST_TEST(Vectors::same(N_VL1Norm(ox), N_VL1Norm_Serial(v.lib_x)));
  // The norm is not trivially zero or one of the inputs.
  BOOST_TEST(N_VWrmsNorm(ox, oy) > 1.0);
}
