#pragma once
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// Singularity of the mass matrix, decided per joint i in ABA's inward pass: with
// D = S^T IA_i S + armature = L diag(d) L^T (unpivoted), M(q) is taken as singular when a pivot
// d_k <= singular_pivot_ratio * (S_k^T IC_i S_k + armature_k), IC_i the composite inertia of i's
// subtree locked rigid (IA_i <= IC_i, so the ratio is in [0, 1] and independent of units). Such a
// pivot is round-off of a cancellation (a massless body whose child joint can absorb the motion)
// or a massless subtree; above the threshold, a near-singular M (tiny masses) gives a finite answer
// accurate to about 1e-16 / ratio. The CasADi twin (symbolic/aba.py) uses the same test. The C++
// recursion forms IC_i only for a pivot below singular_pivot_ratio * (a bound of S_k^T IC_i S_k +
// armature_k, SubtreeExtent in model.hpp): the same decision, without a composite inertia per body.
constexpr double singular_pivot_ratio = 1e-12;

// Articulated-body algorithm, O(n): a = M(q)^-1 (tau - C(q, v) v - g(q) - friction(v) + sum J^T fext).
// Throws InvalidArgument naming the joint when M(q) is singular (see singular_pivot_ratio).
void aba(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
         OutVec a, const Force* fext = nullptr);

}  // namespace pyoptc
