#pragma once
// A flat list of doubles for a controller's snapshot state (Controller::saveState / restoreState):
// StateWriter appends numbers, Eigen blocks and fixed arrays in order; StateReader reads them back
// in the same order and reports a list that is too short instead of reading past its end.
// Every value that goes in comes back bit for bit (doubles are copied, integers and flags are
// small enough to be exact in a double). For saving and restoring snapshots: both may allocate.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace bruce {

class StateWriter {
 public:
  explicit StateWriter(std::vector<double>& out) : out_(out) {}
  void put(double v) { out_.push_back(v); }
  void put(bool v) { out_.push_back(v ? 1.0 : 0.0); }
  void put(int v) { out_.push_back(static_cast<double>(v)); }
  template <typename Derived>
  void put(const Eigen::DenseBase<Derived>& m) {
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) out_.push_back(static_cast<double>(m(r, c)));
  }
  template <typename T, std::size_t N>
  void put(const std::array<T, N>& a) {
    for (const T& v : a) put(v);
  }

 private:
  std::vector<double>& out_;
};

class StateReader {
 public:
  StateReader(const double* begin, const double* end) : p_(begin), end_(end) {}
  explicit StateReader(const std::vector<double>& s) : StateReader(s.data(), s.data() + s.size()) {}
  /// False once a read ran past the end (the values read then are left unchanged).
  bool ok() const { return ok_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  bool get(double& v) { return take(v); }
  bool get(bool& v) {
    double d = 0;
    if (!take(d)) return false;
    v = d != 0.0;
    return true;
  }
  bool get(int& v) {
    double d = 0;
    if (!take(d)) return false;
    v = static_cast<int>(d);
    return true;
  }
  /// Reads m.rows() x m.cols() values (column-major): the size is the receiver's.
  template <typename Derived>
  bool get(Eigen::DenseBase<Derived>& m) {
    if (!ok_ || remaining() < static_cast<std::size_t>(m.size())) return ok_ = false;
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, c) = static_cast<typename Derived::Scalar>(*p_++);
    return true;
  }
  template <typename T, std::size_t N>
  bool get(std::array<T, N>& a) {
    for (T& v : a)
      if (!get(v)) return false;
    return true;
  }

 private:
  const double* p_;
  const double* end_;
  bool ok_ = true;
  bool take(double& v) {
    if (!ok_ || p_ == end_) return ok_ = false;
    v = *p_++;
    return true;
  }
};

}  // namespace bruce
