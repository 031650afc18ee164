#pragma once
// The checks every Model passes, however it was made: ModelBuilder::build (URDF, DH, Python
// builder, rebuilt models) and Model.from_state (pickles, problem and study files) both end in
// validate_model, so there is one definition of a valid model. The tree: parents before children
// in depth-first order, indices, sizes and subspaces that follow the joint types, unique names.
// The numbers: finite and within the physical ranges (|x| <= 1e50 in SI units; a mass, or a
// moment of inertia, is 0 or at least 1e-50). The physics: masses >= 0, inertias positive
// semi-definite, rotations orthonormal, unit axes, limits ordered. Each check throws ModelError
// naming the field and the body; none of them changes the model.
#include <string>
#include <vector>

#include "pyoptc/model.hpp"

namespace pyoptc {

// Masses and moments of inertia below this, but not 0, describe no part (a 1e-50 kg body is 1e-23
// of an electron); their reciprocals would overflow in ABA (1 / 1e-320 = inf).
constexpr double min_magnitude = 1e-50;

// Principal moments l (ascending) of an inertia about its centre of mass, and its two defects at
// tolerance `tol` [kg m^2]: not positive semi-definite (l1 < -tol), triangle inequality broken
// (l1 + l2 < l3 - tol; implies nothing about the algorithms, which only need l >= 0).
struct PrincipalMoments {
  Vec3 l;
  bool psd = true, triangle = true;
};
PrincipalMoments principal_moments(const Mat3& Ic, double tol);

// Largest magnitudes: 1e50 for what a URDF or the builder gives (a link, a joint origin); a body
// merges links through fixed joints (m |r|^2 of n links each within 1e50), so its caps scale with n.
struct Caps {
  double mass = max_magnitude, length = max_magnitude, inertia = max_magnitude;
  static Caps merged(double links) {
    const double length = max_magnitude * links;
    return {max_magnitude * links, length, links * max_magnitude * (1.0 + length * length)};
  }
};

// Mass [kg], centre of mass [m] and inertia about it [kg m^2] of a link or a body: finite, within
// `caps`, mass 0 or >= 1e-50, mass >= 0, the inertia symmetric to `tol`. Throws ModelError starting
// with `what`.
void check_mass_properties(const std::string& what, double mass, const Vec3& com, const Mat3& Ic, double tol,
                           const Caps& caps = Caps());

// The moments of inertia (diagonal of I) are 0 or >= 1e-50 kg m^2.
void check_moments(const std::string& what, const Mat3& I);

// A placement parent -> child (E, r): E orthonormal (to 1e-9), r finite and within max_length [m].
void check_placement(const std::string& what, const Transform& X, double max_length = max_magnitude);

// For the messages of the checks (here and in the builder): a vector as [x, y, z], a number as a
// stream prints it; require throws ModelError(message) unless ok.
std::string str(const Vec3& x);
std::string num(double x);
void require(bool ok, const std::string& message);

// Every check above on the whole model, and the tree's consistency. `notes` receives one line per
// body whose inertia breaks the triangle inequality (a warning, as for a URDF link; not an error).
void validate_model(const Model& model, std::vector<std::string>* notes = nullptr);

}  // namespace pyoptc
