#pragma once
// Per-call workspace of the algorithms. A Data is sized for one model; `Workspace` lends one
// from the calling thread's pool for the duration of a call, so repeated calls allocate
// nothing, threads never share buffers, and a call made from inside another on the same
// thread (a Python controller, an argument whose conversion calls back in) gets its own.
// Its vectors and matrices are allocated by Eigen, at one alignment. Eigen's products and sums
// over entries start their vector part at the first aligned entry of an array, so they
// run on these buffers; each entry an algorithm writes into the caller's arrays (whose addresses
// vary) is computed on its own: a copy, a sum of two, one expression per entry (the same bits
// whatever the addresses, tests/dynamics/test_alignment.py).
#include <cassert>  // (the algorithms' debug checks: assert(fits(model, data, ...)))
#include <initializer_list>
#include <memory>
#include <utility>
#include <vector>

#include "pyoptc/model.hpp"

namespace pyoptc {

struct Data {
  std::vector<Transform> Xup;   // parent body -> body i
  std::vector<Transform> X0;    // world -> body i
  std::vector<Motion> v, a, c;  // body velocity, acceleration, velocity-product acceleration
  std::vector<Vec3> w;          // body angular velocity (rnea / aba carry only this)
  std::vector<Force> f, pA;     // body force, articulated bias force
  std::vector<Inertia> IC;      // composite inertia
  std::vector<ArticulatedInertia> IA;
  std::vector<Force> U;         // per dof: IA S
  std::vector<Mat6> Dinv;       // per body: (S^T IA S)^-1 (top-left nv_joint block)
  Eigen::VectorXd u;            // per dof: tau - S^T pA
  // crba: columns IC S as forces [n; f], per dof, stored by rows
  Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> F;
  Eigen::Matrix<double, Eigen::Dynamic, 3> axis_angle;  // per body: an axis joint's angle, cos, sin (scratch of set_joint_placements, crba)
  std::vector<Force> fext;      // per body external force, body frame
  std::vector<double> slide;    // aba: per body, sum of |q| of the prismatic joints below it [m]
  std::vector<Vec3> g_body;     // energy: gravity in body i's axes [m/s^2]
  std::vector<double> g_dot_origin;  // energy: g . (body i's origin in the world) [m^2/s^2]
  Eigen::VectorXd zero;         // nv zeros (v = 0 or a = 0 arguments)
  // A model with mimic joints (mimic.hpp): its arguments expanded to its tree, the tree's results
  Eigen::VectorXd q_tree, q1_tree, v_tree, a_tree, x_tree;  // (nq_tree x 2, nv_tree x 3)
  Eigen::MatrixXd M_tree, M_mimic, A_tree;          // (nv_tree x nv_tree), (nv x nv) (aba: M's factor), scratch
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_tree;  // (6 x nv_tree)

  explicit Data(const Model& model) { resize(model); }

  // Re-sizes for another model (allocates only when it is larger than any before). A model with mimic
  // joints gets the buffers of its tree (the algorithms run on it) and those of the maps.
  void resize(const Model& model_or_mimic) {
    const Model& model = model_or_mimic.kinematic_tree();
    if (model_or_mimic.tree) {
      q_tree.resize(model.nq), q1_tree.resize(model.nq), v_tree.resize(model.nv), a_tree.resize(model.nv),
          x_tree.resize(model.nv);
      M_tree.resize(model.nv, model.nv), J_tree.resize(6, model.nv);
      M_mimic.resize(model_or_mimic.nv, model_or_mimic.nv);
    }
    const auto nb = static_cast<size_t>(model.n_bodies());
    const auto nv = static_cast<size_t>(model.nv);
    Xup.resize(nb); X0.resize(nb); v.resize(nb); w.resize(nb); a.resize(nb); c.resize(nb);
    f.resize(nb); pA.resize(nb); IC.resize(nb); IA.resize(nb); Dinv.resize(nb); fext.resize(nb);
    slide.resize(nb); g_body.resize(nb); g_dot_origin.resize(nb);
    U.resize(nv);
    if (u.size() != model.nv) u.resize(model.nv), F.resize(6, model.nv), zero.setZero(model.nv);
    axis_angle.resize(model.n_bodies(), 3);
  }

  // True when this Data is sized for `model` (the algorithms assert it in debug builds).
  bool fits(const Model& model_or_mimic) const {
    const Model& model = model_or_mimic.kinematic_tree();
    if (model_or_mimic.tree && (q_tree.size() != model.nq || x_tree.size() != model.nv ||
                                M_mimic.rows() != model_or_mimic.nv))
      return false;
    const auto nb = static_cast<size_t>(model.n_bodies());
    for (size_t n : {Xup.size(), X0.size(), v.size(), w.size(), a.size(), c.size(), f.size(), pA.size(),
                     IC.size(), IA.size(), Dinv.size(), fext.size(), slide.size(), g_body.size(), g_dot_origin.size()})
      if (n != nb) return false;
    return U.size() == static_cast<size_t>(model.nv) && u.size() == model.nv && F.cols() == model.nv &&
           axis_angle.rows() == model.n_bodies() &&
           zero.size() == model.nv;
  }
};

// Debug-build argument check of the algorithms: data fits model, and each vector has its size.
inline bool fits(const Model& model, const Data& data, std::initializer_list<std::pair<Eigen::Index, int>> sizes = {}) {
  for (const auto& [size, expected] : sizes)
    if (size != expected) return false;
  return data.fits(model);
}

// A buffer T (a Data, or any per-model workspace with T(model) and resize(model)) for one call,
// lent by the calling thread's pool and given back when it goes out of scope. Nested calls hold
// different ones; the pool grows to the deepest nesting seen.
template <class T>
class Lent {
 public:
  explicit Lent(const Model& model) {
    auto& idle = pool();
    if (idle.empty()) {
      data_ = std::make_unique<T>(model);
    } else {
      data_ = std::move(idle.back());
      idle.pop_back();
      data_->resize(model);
    }
  }
  ~Lent() {
    try {
      pool().push_back(std::move(data_));
    } catch (...) {  // (no memory to keep it: it is freed instead)
    }
  }
  Lent(const Lent&) = delete;
  Lent& operator=(const Lent&) = delete;
  T& operator*() const { return *data_; }
  T* operator->() const { return data_.get(); }

 private:
  static std::vector<std::unique_ptr<T>>& pool() {
    thread_local std::vector<std::unique_ptr<T>> idle;
    return idle;
  }
  std::unique_ptr<T> data_;
};

// The algorithms' workspace for one call.
using Workspace = Lent<Data>;

}  // namespace pyoptc
