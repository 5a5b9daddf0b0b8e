// The condensed tangent of an REV (docs/couple.md, law.tangent: condensed): the quasi-static
// stiffness of the contact network when the grains are free to move and spin to the new
// equilibrium (fluctuations condensed out), contact set and sliding states frozen.
#include <Eigen/SparseLU>

#include "femdem/couple/rev_material.hpp"
#include "touching_contacts.hpp"

namespace femdem::couple {

using detail::tensor_index;

Eigen::Matrix4d condensed_spatial_tangent(const dem::Rev& rev) {
  // Unknowns per grain p: fluctuation displacement w_p (2) and rotation theta_p (1); the macro
  // increment G moves the centres by G x + w. For a contact (a = first, b = second, l = x_b - x_a,
  // n = l/|l|, t = e3 x n, force f = fn n + ft t on b from a):
  //   dl = G l + w_b - w_a,  rho = r_a theta_a + r_b theta_b (tangential slip from the spins),
  //   df = -K dl + g rho,
  //   K = kn n n^T + kt t t^T (sticking) or s mu kn t n^T (sliding)
  //       - (fn/|l|) t t^T + (ft/|l|) n t^T       (the contact frame turns with l),
  //   g = kt t (sticking) or 0 (sliding),
  // with +df on b, -df on a, and torques -r_b dft on b, -r_a dft on a, where dft = t.df -
  // (fn/|l|) t.dl is the change of ft itself (t turns with l, so t.df also holds fn t.dn).
  // Equilibrium of every grain's force and torque increments gives a sparse system
  // M y = -B G for y = (w, theta);
  // then d sigma = -(1/S) sum (df (x) l + f (x) dl) - sigma tr G as in the affine tangent,
  // whose derivation (docs/couple.md §2) this extends.
  const dem::RevState& s = rev.state();
  const dem::ContactMaterial& m = s.material;
  const std::size_t n_grains = s.size();
  const double area = rev.cell_area();

  struct Contact {
    std::uint32_t a, b;
    Eigen::Vector2d l, f, g;
    Eigen::Matrix2d K;
    Eigen::RowVector2d dft_dl;  // d ft / d dl: the torques -r ft need d ft, which is not t.df
  };
  std::vector<Contact> contacts;
  Eigen::Matrix2d sum_fl = Eigen::Matrix2d::Zero();
  detail::for_each_touching_contact(rev, [&](const detail::TouchingContact& touching) {
    const Eigen::Vector2d &n = touching.n, &t = touching.t;
    Contact c{touching.a,
              touching.b,
              touching.l,
              touching.f,
              Eigen::Vector2d::Zero(),
              Eigen::Matrix2d::Zero(),
              Eigen::RowVector2d::Zero()};
    c.K = m.normal_stiffness * n * n.transpose() -
          (touching.fn / touching.dist) * t * t.transpose() +
          (touching.ft / touching.dist) * n * t.transpose();
    if (touching.sliding) {
      c.dft_dl =
          -(touching.ft >= 0.0 ? 1.0 : -1.0) * m.friction * m.normal_stiffness * n.transpose();
    } else {
      c.dft_dl = -m.tangential_stiffness * t.transpose();
      c.g = m.tangential_stiffness * t;
    }
    c.K -= t * c.dft_dl;
    sum_fl += c.f * c.l.transpose();
    contacts.push_back(c);
  });
  const Eigen::Matrix2d sigma = -sum_fl / area;

  // Assemble M (3N x 3N) and B (3N x 4): residual of grain equilibrium r = M y + B G.
  // df depends on y through dl (w_b - w_a) and rho; the rows are the force / torque balances.
  const int dofs = static_cast<int>(3 * n_grains);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(contacts.size() * 36 + dofs);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(dofs, 4);
  for (const Contact& c : contacts) {
    // df = J_y y + J_G G with J_y the 2 x 6 derivative over (w_a, theta_a, w_b, theta_b).
    Eigen::Matrix<double, 2, 6> Jy;
    Jy.block<2, 2>(0, 0) = c.K;       // w_a enters dl with a minus sign
    Jy.col(2) = c.g * s.radius[c.a];  // theta_a
    Jy.block<2, 2>(0, 3) = -c.K;      // w_b
    Jy.col(5) = c.g * s.radius[c.b];  // theta_b
    Eigen::Matrix<double, 2, 4> JG;   // d(dl)/dG_kl = e_k l_l
    for (int k = 0; k < 2; ++k)
      for (int L = 0; L < 2; ++L) JG.col(tensor_index(k, L)) = -c.K.col(k) * c.l(L);
    // d ft over the same unknowns, and over G (through dl = G l).
    const double dft_drho = c.g.norm();  // kt when sticking, 0 when sliding
    Eigen::Matrix<double, 1, 6> dft_y;
    dft_y << -c.dft_dl, dft_drho * s.radius[c.a], c.dft_dl, dft_drho * s.radius[c.b];
    Eigen::Matrix<double, 1, 4> dft_G;
    for (int k = 0; k < 2; ++k)
      for (int L = 0; L < 2; ++L) dft_G(tensor_index(k, L)) = c.dft_dl(k) * c.l(L);
    // Rows: force on a = -df, torque on a = -r_a dft, force on b = +df, torque on b = -r_b dft.
    Eigen::Matrix<double, 6, 6> My;
    Eigen::Matrix<double, 6, 4> MG;
    My << -Jy, -s.radius[c.a] * dft_y, Jy, -s.radius[c.b] * dft_y;
    MG << -JG, -s.radius[c.a] * dft_G, JG, -s.radius[c.b] * dft_G;
    const int base[2] = {static_cast<int>(3 * c.a), static_cast<int>(3 * c.b)};
    for (int r = 0; r < 6; ++r) {
      const int row = base[r / 3] + r % 3;
      for (int col = 0; col < 6; ++col)
        entries.emplace_back(row, base[col / 3] + col % 3, My(r, col));
      B.row(row) += MG.row(r);
    }
  }
  // Rattlers and the uniform translation have no stiffness: a tiny spring to the affine
  // position (1e-9 kn, and kn a^2 for spins) makes M regular without changing the loaded modes.
  const double tiny = 1e-9 * m.normal_stiffness;
  for (std::size_t p = 0; p < n_grains; ++p)
    for (int d = 0; d < 3; ++d)
      entries.emplace_back(static_cast<int>(3 * p + d), static_cast<int>(3 * p + d),
                           -tiny * (d == 2 ? s.radius[p] * s.radius[p] : 1.0));
  Eigen::SparseMatrix<double> M(dofs, dofs);
  M.setFromTriplets(entries.begin(), entries.end());
  M.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(M);
  if (lu.info() != Eigen::Success) return contact_spatial_tangent(rev);  // degenerate network
  const Eigen::MatrixXd Y = lu.solve(-B);  // 3N x 4: fluctuation per unit G_kl

  Eigen::Matrix4d c = Eigen::Matrix4d::Zero();
  for (int col = 0; col < 4; ++col) {
    Eigen::Matrix2d G = Eigen::Matrix2d::Zero();
    G(col / 2, col % 2) = 1.0;
    Eigen::Matrix2d dsum = Eigen::Matrix2d::Zero();
    for (const Contact& k : contacts) {
      const Eigen::Vector2d w_a = Y.block<2, 1>(3 * k.a, col), w_b = Y.block<2, 1>(3 * k.b, col);
      const double rho = s.radius[k.a] * Y(3 * k.a + 2, col) + s.radius[k.b] * Y(3 * k.b + 2, col);
      const Eigen::Vector2d dl = G * k.l + w_b - w_a;
      const Eigen::Vector2d df = -k.K * dl + k.g * rho;
      dsum += df * k.l.transpose() + k.f * dl.transpose();
    }
    const Eigen::Matrix2d dsigma = -dsum / area - sigma * G.trace();
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) c(tensor_index(i, j), col) = dsigma(i, j);
  }
  return c;
}

}  // namespace femdem::couple
