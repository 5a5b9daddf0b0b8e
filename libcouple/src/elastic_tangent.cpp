// The elastic (affine, frozen-contact) tangent of an REV and the spatial -> material conversion.
#include <cmath>

#include "femdem/couple/rev_material.hpp"
#include "touching_contacts.hpp"

namespace femdem::couple {

using detail::tensor_index;

namespace {
// The 2D permutation symbol e_kl, 0-based: e(0, 1) = 1 (e12), e(1, 0) = -1 (e21).
double permutation(int k, int l) {
  return k == l ? 0.0 : (k == 0 ? 1.0 : -1.0);
}
}  // namespace

Eigen::Matrix4d contact_spatial_tangent(const dem::Rev& rev) {
  // Affine motion dx = G x of every grain centre, the grains co-rotating with the continuum
  // spin theta = (G21 - G12)/2 (the skew part of G), contact set and sliding states frozen.
  // For a contact (forces on grain 2 from 1, l = x2 - x1, n = l/|l|, t = e3 x n, radii r1, r2):
  //   f = fn n + ft t, fn = kn delta - fc (cemented), dl = G l,
  //   d delta = -n.G l, dn = t (t.G l)/|l|, dt = -n (t.G l)/|l|,
  // and the tangential slip of the contact point of 2 relative to that of 1 is libdem's
  // (contact_loop_scalar.cpp: t.(v2 - v1 + L l) - (omega1 r1 + omega2 r2)) with both spins theta:
  //   du_t = t.G l - theta (r1 + r2),  theta = -(1/2) e_kl G_kl (e12 = 1, e21 = -1),
  //   d fn = -kn n.G l, d ft = -kt du_t (sticking) or -s mu kn n.G l (sliding, s = sign ft),
  // and sigma = -(1/S) sum f (x) l with dS = S tr G give d sigma_ij = c_ijkl G_kl with
  //   c_ijkl = (1/S) sum [ kn n_i l_j n_k l_l + kt t_i l_j (t_k l_l + (r1 + r2) e_kl / 2)
  //                        (or s mu kn t_i l_j n_k l_l when sliding)
  //                        - (fn/|l|) t_i l_j t_k l_l + (ft/|l|) n_i l_j t_k l_l
  //                        - f_i delta_jk l_l ]  - sigma_ij delta_kl.
  // A pure spin G = W (t.W l = theta |l|) then gives d sigma = W sigma - sigma W plus, from
  // du_t = -theta delta (the contact points are the overlap delta apart), the term
  // -(1/S) sum kt theta delta t (x) l, of relative size kt delta / (kn |l|) against a shear.
  // Without the spins (the tangent before) the slip t.W l = theta |l| made a spin as stiff as a
  // shear.
  const dem::RevState& s = rev.state();
  const dem::ContactMaterial& m = s.material;
  Eigen::Matrix4d c = Eigen::Matrix4d::Zero();
  Eigen::Matrix2d sum_fl = Eigen::Matrix2d::Zero();
  const double area = rev.cell_area();
  detail::for_each_touching_contact(rev, [&](const detail::TouchingContact& contact) {
    const Eigen::Vector2d &l = contact.l, &n = contact.n, &t = contact.t, &f = contact.f;
    const double fn = contact.fn, ft = contact.ft, dist = contact.dist;
    const double spin_lever = 0.5 * (s.radius[contact.a] + s.radius[contact.b]);
    sum_fl += f * l.transpose();
    const double sgn = ft >= 0.0 ? 1.0 : -1.0;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int kk = 0; kk < 2; ++kk)
          for (int ll = 0; ll < 2; ++ll) {
            double v = m.normal_stiffness * n(i) * l(j) * n(kk) * l(ll);
            if (contact.sliding)
              v += sgn * m.friction * m.normal_stiffness * t(i) * l(j) * n(kk) * l(ll);
            else
              v += m.tangential_stiffness * t(i) * l(j) *
                   (t(kk) * l(ll) + spin_lever * permutation(kk, ll));
            v += -(fn / dist) * t(i) * l(j) * t(kk) * l(ll) +
                 (ft / dist) * n(i) * l(j) * t(kk) * l(ll);
            if (j == kk) v -= f(i) * l(ll);
            c(tensor_index(i, j), tensor_index(kk, ll)) += v;
          }
  });
  c /= area;
  const Eigen::Matrix2d sigma = -sum_fl / area;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int kk = 0; kk < 2; ++kk) c(tensor_index(i, j), tensor_index(kk, kk)) -= sigma(i, j);
  return c;
}

Eigen::Matrix4d spatial_to_material_tangent(const Eigen::Matrix4d& c, const Eigen::Matrix2d& sigma,
                                            const Eigen::Matrix2d& F) {
  const Eigen::Matrix2d Fi = F.inverse();
  const double J = F.determinant();
  // Spatial modulus including the terms of P = J sigma F^-T.
  Eigen::Matrix4d e = c;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l)
          e(tensor_index(i, j), tensor_index(k, l)) +=
              (k == l ? sigma(i, j) : 0.0) - (j == k ? sigma(i, l) : 0.0);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i)
    for (int J2 = 0; J2 < 2; ++J2)
      for (int k = 0; k < 2; ++k)
        for (int L = 0; L < 2; ++L) {
          double v = 0.0;
          for (int j = 0; j < 2; ++j)
            for (int l = 0; l < 2; ++l)
              v += Fi(J2, j) * Fi(L, l) * e(tensor_index(i, j), tensor_index(k, l));
          A(tensor_index(i, J2), tensor_index(k, L)) = J * v;
        }
  return A;
}

Eigen::Matrix2d first_piola(const Eigen::Matrix2d& sigma, const Eigen::Matrix2d& F) {
  return F.determinant() * sigma * F.inverse().transpose();
}

Eigen::Matrix4d rotate4(const Eigen::Matrix4d& T, const Eigen::Matrix2d& Q) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int cc = 0; cc < 2; ++cc)
        for (int d = 0; d < 2; ++d) {
          double v = 0.0;
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
              for (int k = 0; k < 2; ++k)
                for (int l = 0; l < 2; ++l)
                  v += Q(a, i) * Q(b, j) * Q(cc, k) * Q(d, l) *
                       T(tensor_index(i, j), tensor_index(k, l));
          out(tensor_index(a, b), tensor_index(cc, d)) = v;
        }
  return out;
}

}  // namespace femdem::couple
