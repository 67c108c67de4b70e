#include "fusion/rate_model.h"

#include <cmath>

namespace twinspin {

namespace {

using namespace state;

struct Blocks {
  Eigen::Map<const Mat3> C_a;
  Eigen::Map<const Mat3> C_b;
  Vec3 eps_a;
  Vec3 eps_b;
  double delta;
  explicit Blocks(const StateVec& x)
      : C_a(x.data() + kCA), C_b(x.data() + kCB), eps_a(x.segment<3>(kEpsA)), eps_b(x.segment<3>(kEpsB)),
        delta(x(kDelta)) {}
};

// The body rates multiplying delta: A about x_b, B about y_b (MODEL.md §5, delta column).
Vec3 delta_rate_a(const Blocks& s, const Mat3& C_pA_b, const Vec3& jf_a, DeltaColumn mode) {
  if (mode == DeltaColumn::kLiteral) return C_pA_b * jf_a;
  return C_pA_b * ((Mat3::Identity() - s.C_a) * (jf_a - s.eps_a));
}

Vec3 delta_rate_b(const Blocks& s, const Mat3& C_pB_b, const Vec3& jf_b, DeltaColumn mode) {
  if (mode == DeltaColumn::kLiteral) return C_pB_b * jf_b;
  return C_pB_b * ((Mat3::Identity() - s.C_b) * (jf_b - s.eps_b));
}

Vec3 residual(const Blocks& s, const Mat3& C_pA_b, const Mat3& C_pB_b, const RateReadings& j,
              const Vec3& w_a, const Vec3& w_b) {
  const Vec3 u_a = s.C_a * j.gyro_a_f + s.eps_a;
  const Vec3 u_b = s.C_b * j.gyro_b_f + s.eps_b;
  const Vec3 d = C_pA_b * j.gyro_a - C_pB_b * j.gyro_b;
  Vec3 e = C_pA_b * u_a - C_pB_b * u_b;
  e.x() -= s.delta * w_b.y();
  e.y() += s.delta * w_a.x();
  return e - d;
}

}  // namespace

Vec3 rate_residual(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode) {
  const Blocks s(x);
  const Mat3 C_pA_b = C_b_pA(phi_a).transpose();
  const Mat3 C_pB_b = C_b_pB_tilde(phi_b).transpose();
  return residual(s, C_pA_b, C_pB_b, j, delta_rate_a(s, C_pA_b, j.gyro_a_f, mode),
                  delta_rate_b(s, C_pB_b, j.gyro_b_f, mode));
}

Vec3 rate_residual_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j,
                            DeltaColumn mode, Mat3xN& dr_dx) {
  const Blocks s(x);
  const Mat3 C_pA_b = C_b_pA(phi_a).transpose();
  const Mat3 C_pB_b = C_b_pB_tilde(phi_b).transpose();
  const Mat3 dC_pA_b = dC_b_pA(phi_a).transpose();
  const Mat3 dC_pB_b = dC_b_pB_tilde(phi_b).transpose();
  const Vec3 w_a = delta_rate_a(s, C_pA_b, j.gyro_a_f, mode);
  const Vec3 w_b = delta_rate_b(s, C_pB_b, j.gyro_b_f, mode);

  // Linear part: F(1..3,:) over x~ (MODEL.md §5), in block form.
  for (int col = 0; col < 3; ++col) {
    dr_dx.block<3, 3>(0, kCA + 3 * col) = j.gyro_a_f(col) * C_pA_b;
    dr_dx.block<3, 3>(0, kCB + 3 * col) = -j.gyro_b_f(col) * C_pB_b;
  }
  dr_dx.block<3, 3>(0, kEpsA) = C_pA_b;
  dr_dx.block<3, 3>(0, kEpsB) = -C_pB_b;
  dr_dx.col(kDelta) = Vec3(-w_b.y(), w_a.x(), 0.0);

  // Table angles: d/dphi of C_pA_b (u_A - J_A) and of -C_pB_b (u_B - J_B), plus delta terms.
  const Vec3 u_a = s.C_a * j.gyro_a_f + s.eps_a;
  const Vec3 u_b = s.C_b * j.gyro_b_f + s.eps_b;
  dr_dx.col(kPhiA) = dC_pA_b * (u_a - j.gyro_a);
  dr_dx.col(kPhiB) = -dC_pB_b * (u_b - j.gyro_b);
  const Vec3 ja_src = mode == DeltaColumn::kLiteral ? j.gyro_a_f : Vec3((Mat3::Identity() - s.C_a) * (j.gyro_a_f - s.eps_a));
  const Vec3 jb_src = mode == DeltaColumn::kLiteral ? j.gyro_b_f : Vec3((Mat3::Identity() - s.C_b) * (j.gyro_b_f - s.eps_b));
  dr_dx(1, kPhiA) += s.delta * (dC_pA_b.row(0) * ja_src)(0);
  dr_dx(0, kPhiB) -= s.delta * (dC_pB_b.row(1) * jb_src)(0);

  if (mode == DeltaColumn::kCorrected) {
    // Bilinear delta * C terms: w_a.x = C_pA_b.row(0) (E - C_A)(Jf_A - eps_A), likewise w_b.y.
    const Vec3 da = j.gyro_a_f - s.eps_a;
    const Vec3 db = j.gyro_b_f - s.eps_b;
    for (int col = 0; col < 3; ++col) {
      for (int row = 0; row < 3; ++row) {
        dr_dx(1, kCA + 3 * col + row) -= s.delta * C_pA_b(0, row) * da(col);
        dr_dx(0, kCB + 3 * col + row) += s.delta * C_pB_b(1, row) * db(col);
      }
    }
    dr_dx.block<1, 3>(1, kEpsA) -= s.delta * (C_pA_b.row(0) * (Mat3::Identity() - s.C_a));
    dr_dx.block<1, 3>(0, kEpsB) += s.delta * (C_pB_b.row(1) * (Mat3::Identity() - s.C_b));
  }
  return residual(s, C_pA_b, C_pB_b, j, w_a, w_b);
}

Mat3x6 noise_rows(double phi_a, double phi_b) {
  Mat3x6 g;
  g.block<3, 3>(0, 0) = C_b_pA(phi_a).transpose();
  g.block<3, 3>(0, 3) = -C_b_pB_tilde(phi_b).transpose();
  return g;
}

Eigen::Matrix<double, 3, kNErr> printed_F_rows(double phi_a, double phi_b, const Vec3& J_a, const Vec3& J_b) {
  const double cA = std::cos(phi_a), sA = std::sin(phi_a), cB = std::cos(phi_b), sB = std::sin(phi_b);
  const double ax = J_a.x(), ay = J_a.y(), az = J_a.z(), bx = J_b.x(), by = J_b.y(), bz = J_b.z();
  Eigen::Matrix<double, 3, kNErr> f;
  // clang-format off
  f.row(0) << ax * cA, 0, ax * sA,  ay * cA, 0, ay * sA,  az * cA, 0, az * sA,  cA, 0, sA,
              -bx, 0, 0,  -by, 0, 0,  -bz, 0, 0,  -1, 0, 0,  -by * cB + bz * sB;
  f.row(1) << 0, ax, 0,  0, ay, 0,  0, az, 0,  0, 1, 0,
              0, -bx * cB, bx * sB,  0, -by * cB, by * sB,  0, -bz * cB, bz * sB,
              0, -cB, sB,  ax * cA + az * sA;
  f.row(2) << -ax * sA, 0, ax * cA,  -ay * sA, 0, ay * cA,  -az * sA, 0, az * cA,  -sA, 0, cA,
              0, -bx * sB, -bx * cB,  0, -by * sB, -by * cB,  0, -bz * sB, -bz * cB,
              0, -sB, -cB,  0;
  // clang-format on
  return f;
}

}  // namespace twinspin
