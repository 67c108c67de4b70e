#include "fusion/rate_model.h"

#include <array>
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
  Eigen::Map<const Mat3> G_a;
  Eigen::Map<const Mat3> G_b;
  double tau;
  explicit Blocks(const StateVec& x)
      : C_a(x.data() + kCA),
        C_b(x.data() + kCB),
        eps_a(x.segment<3>(kEpsA)),
        eps_b(x.segment<3>(kEpsB)),
        delta(x(kDelta)),
        G_a(x.data() + kGA),
        G_b(x.data() + kGB),
        tau(x(kTau)) {}
  // e_B of the header: bias and the time offset tau dJ_B/dt (MODEL.md §11).
  [[nodiscard]] Vec3 additive_b(const RateReadings& j) const { return eps_b + tau * j.gyro_b_dot_f; }
};

// The specific force for the g-sensitivity terms (MODEL.md §11), f_A' = C_b_pA f^ and
// f_B' = C_b_pB f^ from one body-frame force f^ = (C_pA_b f_A + C_pB_b f_B) / 2 of both
// accelerometers, and their derivatives by phi_a, phi_b, delta. Both IMUs feel the same
// specific force; taking it from one estimate for both keeps the part of G the gyro
// difference cannot see (G_A = G_B = k E, fusion/rate_model.h) exactly unseen, where each
// IMU's own reading (its bias and noise differ) would let any model error leak into k.
struct CommonForce {
  Vec3 f_a, f_b;
  std::array<Vec3, 3> df_a, df_b;  // d/dphi_a, d/dphi_b, d/ddelta
};

Mat3 dC_delta(double delta) {
  const double c = std::cos(delta), s = std::sin(delta);
  Mat3 d;
  d << -s, c, 0.0, -c, -s, 0.0, 0.0, 0.0, 0.0;
  return d;
}

void common_force(const Mat3& C_pA_b, const Mat3& Ct_pB_b, double phi_a, double phi_b, double delta,
                  const RateReadings& j, bool with_jacobian, CommonForce& out) {
  const Mat3 Cd = C_delta(delta);
  const Vec3 fb_b = Ct_pB_b * j.accel_b_f;  // B's force in the delta-turned body axes
  const Vec3 f = 0.5 * (C_pA_b * j.accel_a_f + Cd.transpose() * fb_b);
  const Mat3 Ct_b_pB = Ct_pB_b.transpose();
  out.f_a = C_pA_b.transpose() * f;
  out.f_b = Ct_b_pB * (Cd * f);
  if (!with_jacobian) return;
  const Mat3 dA = dC_b_pA(phi_a), dB = dC_b_pB_tilde(phi_b), dD = dC_delta(delta);
  // d f^ by phi_a, phi_b, delta
  const std::array<Vec3, 3> df = {Vec3(0.5 * dA.transpose() * j.accel_a_f),
                                  Vec3(0.5 * Cd.transpose() * (dB.transpose() * j.accel_b_f)),
                                  Vec3(0.5 * dD.transpose() * fb_b)};
  for (int k = 0; k < 3; ++k) {
    out.df_a[k] = C_pA_b.transpose() * df[k];
    out.df_b[k] = Ct_b_pB * (Cd * df[k]);
  }
  out.df_a[0] += dA * f;
  out.df_b[1] += dB * (Cd * f);
  out.df_b[2] += Ct_b_pB * (dD * f);
}

// The columns of cs(G) for a term M G f (MODEL.md §11): the block of column c of G is
// f(c) M.
void g_sensitivity_columns(Mat3xN& d, int base, const Mat3& M, const Vec3& f) {
  for (int col = 0; col < 3; ++col) d.block<3, 3>(0, base + 3 * col) = f(col) * M;
}

// ---- kCorrected: the exact two-IMU rate equations ------------------------------------

// a and b of the header (the body-frame rates of IMU A and B with their errors removed),
// from the raw readings, and (with_jacobian) from the F readings with da/dx, db/dx.
struct ImuRates {
  Mat3 C_pA_b, C_pB_b;
  Vec3 a, b;      // raw readings in the data term
  Vec3 a_f, b_f;  // F readings throughout (the Jacobians' coefficients)
  Mat3xN da, db;
};

void imu_rates(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, bool with_jacobian,
               ImuRates& out) {
  const Blocks st(x);
  out.C_pA_b = C_b_pA(phi_a).transpose();
  out.C_pB_b = C_b_pB_tilde(phi_b).transpose();
  const Vec3& e_a = st.eps_a;
  const Vec3 e_b = st.additive_b(j);
  const Vec3 d_a = j.gyro_a_f - e_a, d_b = j.gyro_b_f - e_b;
  CommonForce f;
  common_force(out.C_pA_b, out.C_pB_b, phi_a, phi_b, st.delta, j, with_jacobian, f);
  const Vec3 g_a = st.G_a * f.f_a, g_b = st.G_b * f.f_b;  // MODEL.md §11: G_kappa f_kappa
  out.a = out.C_pA_b * (j.gyro_a - e_a - st.C_a * d_a - g_a);
  out.b = out.C_pB_b * (j.gyro_b - e_b - st.C_b * d_b - g_b);
  if (!with_jacobian) return;
  const Vec3 q_a = (Mat3::Identity() - st.C_a) * d_a - g_a, q_b = (Mat3::Identity() - st.C_b) * d_b - g_b;
  out.a_f = out.C_pA_b * q_a;
  out.b_f = out.C_pB_b * q_b;
  out.da.setZero();
  out.db.setZero();
  for (int col = 0; col < 3; ++col) {
    out.da.block<3, 3>(0, kCA + 3 * col) = -d_a(col) * out.C_pA_b;  // da/dC_A(i, col) = -C_pA_b(:, i) d_a(col)
    out.db.block<3, 3>(0, kCB + 3 * col) = -d_b(col) * out.C_pB_b;
  }
  const Mat3 de_a = -out.C_pA_b * (Mat3::Identity() - st.C_a);  // da/de_A
  const Mat3 de_b = -out.C_pB_b * (Mat3::Identity() - st.C_b);
  out.da.block<3, 3>(0, kEpsA) = de_a;
  out.db.block<3, 3>(0, kEpsB) = de_b;
  g_sensitivity_columns(out.da, kGA, -out.C_pA_b, f.f_a);
  g_sensitivity_columns(out.db, kGB, -out.C_pB_b, f.f_b);
  out.db.col(kTau) = de_b * j.gyro_b_dot_f;
  out.da.col(kPhiA) = dC_b_pA(phi_a).transpose() * q_a;
  out.db.col(kPhiB) = dC_b_pB_tilde(phi_b).transpose() * q_b;
  // The common force turns with the table angles and delta.
  constexpr std::array<int, 3> kBy = {kPhiA, kPhiB, kDelta};
  for (int k = 0; k < 3; ++k) {
    out.da.col(kBy[k]) -= out.C_pA_b * (st.G_a * f.df_a[k]);
    out.db.col(kBy[k]) -= out.C_pB_b * (st.G_b * f.df_b[k]);
  }
}

}  // namespace

GSensitivityRates g_sensitivity_rates(const StateVec& x, double phi_a, double phi_b, const RateReadings& j) {
  const Blocks st(x);
  CommonForce f;
  common_force(C_b_pA(phi_a).transpose(), C_b_pB_tilde(phi_b).transpose(), phi_a, phi_b, st.delta, j, false, f);
  return {st.G_a * f.f_a, st.G_b * f.f_b};
}

namespace {

Vec3 exact_residual(const Vec3& a, const Vec3& b, double delta) {
  const double c = std::cos(delta), s = std::sin(delta);
  return Vec3(b.x() - (a.x() + s * b.y()) / c, -a.y() + (s * a.x() + b.y()) / c, b.z() - a.z());
}

// r and its Jacobians from the IMU rates (exact model).
Vec3 exact_from(const ImuRates& m, double delta, Mat3xN& dr_dx, Mat3x6& G) {
  const double c = std::cos(delta), s = std::sin(delta);
  Mat3 Ma, Mb;  // dr/da, dr/db
  Ma << -1.0 / c, 0.0, 0.0, s / c, -1.0, 0.0, 0.0, 0.0, -1.0;
  Mb << 1.0, -s / c, 0.0, 0.0, 1.0 / c, 0.0, 0.0, 0.0, 1.0;
  dr_dx.noalias() = Ma * m.da;
  dr_dx.noalias() += Mb * m.db;
  dr_dx.col(kDelta) += Vec3(-(m.b_f.y() + s * m.a_f.x()) / (c * c), (m.a_f.x() + s * m.b_f.y()) / (c * c), 0.0);
  G.block<3, 3>(0, 0) = -Ma * m.C_pA_b;
  G.block<3, 3>(0, 3) = -Mb * m.C_pB_b;
  return exact_residual(m.a, m.b, delta);
}

Vec3 exact(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, Mat3xN* dr_dx, Mat3x6* G) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, dr_dx != nullptr, m);
  if (dr_dx == nullptr) return exact_residual(m.a, m.b, x(kDelta));
  return exact_from(m, x(kDelta), *dr_dx, *G);
}

// omega_ib_b from a and b (header of rate_model.h): x from A, y from B, z weighted.
double z_weight_a(RateSource src) { return src == RateSource::kBothImus ? 0.5 : 0.0; }

// ---- kLiteral: the linear form printed in MODEL.md ------------------------------------

Vec3 literal(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, Mat3xN* dr_dx, Mat3x6* G) {
  const Blocks st(x);
  const Mat3 C_pA_b = C_b_pA(phi_a).transpose();
  const Mat3 C_pB_b = C_b_pB_tilde(phi_b).transpose();
  // e = C_pA_b u_A - C~_pB_b u_B + delta [-w_y, w_x, 0] with w from the raw F readings.
  CommonForce f;
  common_force(C_pA_b, C_pB_b, phi_a, phi_b, st.delta, j, dr_dx != nullptr, f);
  const Vec3 u_a = st.C_a * j.gyro_a_f + st.eps_a + st.G_a * f.f_a;
  const Vec3 u_b = st.C_b * j.gyro_b_f + st.additive_b(j) + st.G_b * f.f_b;
  const Vec3 w_a = C_pA_b * j.gyro_a_f, w_b = C_pB_b * j.gyro_b_f;
  Vec3 e = C_pA_b * u_a - C_pB_b * u_b;
  e.x() -= st.delta * w_b.y();
  e.y() += st.delta * w_a.x();
  const Vec3 r = e - (C_pA_b * j.gyro_a - C_pB_b * j.gyro_b);
  if (dr_dx == nullptr) return r;

  for (int col = 0; col < 3; ++col) {
    dr_dx->block<3, 3>(0, kCA + 3 * col) = j.gyro_a_f(col) * C_pA_b;
    dr_dx->block<3, 3>(0, kCB + 3 * col) = -j.gyro_b_f(col) * C_pB_b;
  }
  dr_dx->block<3, 3>(0, kEpsA) = C_pA_b;
  dr_dx->block<3, 3>(0, kEpsB) = -C_pB_b;
  g_sensitivity_columns(*dr_dx, kGA, C_pA_b, f.f_a);
  g_sensitivity_columns(*dr_dx, kGB, -C_pB_b, f.f_b);
  dr_dx->col(kTau) = -C_pB_b * j.gyro_b_dot_f;
  dr_dx->col(kDelta) = Vec3(-w_b.y(), w_a.x(), 0.0);
  const Mat3 dC_pA_b = dC_b_pA(phi_a).transpose();
  const Mat3 dC_pB_b = dC_b_pB_tilde(phi_b).transpose();
  dr_dx->col(kPhiA) = dC_pA_b * (u_a - j.gyro_a);
  dr_dx->col(kPhiB) = -dC_pB_b * (u_b - j.gyro_b);
  (*dr_dx)(1, kPhiA) += st.delta * (dC_pA_b.row(0) * j.gyro_a_f)(0);
  (*dr_dx)(0, kPhiB) -= st.delta * (dC_pB_b.row(1) * j.gyro_b_f)(0);
  constexpr std::array<int, 3> kBy = {kPhiA, kPhiB, kDelta};  // the common force turns with them
  for (int k = 0; k < 3; ++k) dr_dx->col(kBy[k]) += C_pA_b * (st.G_a * f.df_a[k]) - C_pB_b * (st.G_b * f.df_b[k]);
  *G = noise_rows(phi_a, phi_b);
  return r;
}

}  // namespace

Vec3 rate_residual(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode) {
  return mode == DeltaColumn::kLiteral ? literal(x, phi_a, phi_b, j, nullptr, nullptr)
                                       : exact(x, phi_a, phi_b, j, nullptr, nullptr);
}

Vec3 rate_residual_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode,
                            Mat3xN& dr_dx, Mat3x6& G) {
  return mode == DeltaColumn::kLiteral ? literal(x, phi_a, phi_b, j, &dr_dx, &G)
                                       : exact(x, phi_a, phi_b, j, &dr_dx, &G);
}

Vec3 body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, RateSource src) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, false, m);
  const double delta = x(kDelta), w = z_weight_a(src);
  return Vec3(m.a.x(), (std::sin(delta) * m.a.x() + m.b.y()) / std::cos(delta), w * m.a.z() + (1.0 - w) * m.b.z());
}

namespace {

// omega and its Jacobians from the IMU rates.
Vec3 body_rate_from(const ImuRates& m, double delta, RateSource src, Mat3xN& dw_dx, Mat3x6& dw_dv) {
  const double w = z_weight_a(src);
  const double c = std::cos(delta), s = std::sin(delta);
  dw_dx.row(0) = m.da.row(0);
  dw_dx.row(1) = (s * m.da.row(0) + m.db.row(1)) / c;
  dw_dx.row(2) = w * m.da.row(2) + (1.0 - w) * m.db.row(2);
  dw_dx(1, kDelta) += (m.a_f.x() + s * m.b_f.y()) / (c * c);
  dw_dv.setZero();
  dw_dv.block<1, 3>(0, 0) = m.C_pA_b.row(0);
  dw_dv.block<1, 3>(1, 0) = (s / c) * m.C_pA_b.row(0);
  dw_dv.block<1, 3>(1, 3) = m.C_pB_b.row(1) / c;
  dw_dv.block<1, 3>(2, 0) = w * m.C_pA_b.row(2);
  dw_dv.block<1, 3>(2, 3) = (1.0 - w) * m.C_pB_b.row(2);
  return Vec3(m.a.x(), (s * m.a.x() + m.b.y()) / c, w * m.a.z() + (1.0 - w) * m.b.z());
}

}  // namespace

Vec3 body_rate_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, RateSource src,
                        Mat3xN& dw_dx, Mat3x6& dw_dv) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, true, m);
  return body_rate_from(m, x(kDelta), src, dw_dx, dw_dv);
}

void rate_model_jacobians(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, DeltaColumn mode,
                          RateSource src, bool with_body_rate, RateJacobians& out) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, true, m);
  out.r = mode == DeltaColumn::kLiteral ? literal(x, phi_a, phi_b, j, &out.dr_dx, &out.G)
                                        : exact_from(m, x(kDelta), out.dr_dx, out.G);
  if (with_body_rate) out.omega = body_rate_from(m, x(kDelta), src, out.dw_dx, out.dw_dv);
}

Vec3 single_imu_body_rate(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, bool imu_a,
                          double table_rate) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, false, m);
  if (imu_a) return m.a - Vec3(0.0, table_rate, 0.0);
  return C_delta(x(kDelta)).transpose() * (m.b - Vec3(table_rate, 0.0, 0.0));
}

void single_imu_body_rate_jacobian(const StateVec& x, double phi_a, double phi_b, const RateReadings& j, bool imu_a,
                                   const Vec3& omega, Mat3xN& dw_dx, Mat3x6& dw_dv) {
  ImuRates m;
  imu_rates(x, phi_a, phi_b, j, true, m);
  dw_dv.setZero();
  if (imu_a) {
    dw_dx = m.da;
    dw_dv.block<3, 3>(0, 0) = m.C_pA_b;
    return;
  }
  // omega = C_delta^T (b - [phiB_dot, 0, 0]), and b - [phiB_dot, 0, 0] = C_delta omega.
  const Mat3 Cd = C_delta(x(kDelta));
  dw_dx.noalias() = Cd.transpose() * m.db;
  dw_dx.col(kDelta) += dC_delta(x(kDelta)).transpose() * (Cd * omega);
  dw_dv.block<3, 3>(0, 3) = Cd.transpose() * m.C_pB_b;
}

Mat3x6 noise_rows(double phi_a, double phi_b) {
  Mat3x6 g;
  g.block<3, 3>(0, 0) = C_b_pA(phi_a).transpose();
  g.block<3, 3>(0, 3) = -C_b_pB_tilde(phi_b).transpose();
  return g;
}

Eigen::Matrix<double, 3, kNErrThesis> printed_F_rows(double phi_a, double phi_b, const Vec3& J_a, const Vec3& J_b) {
  const double cA = std::cos(phi_a), sA = std::sin(phi_a), cB = std::cos(phi_b), sB = std::sin(phi_b);
  const double ax = J_a.x(), ay = J_a.y(), az = J_a.z(), bx = J_b.x(), by = J_b.y(), bz = J_b.z();
  Eigen::Matrix<double, 3, kNErrThesis> f;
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
