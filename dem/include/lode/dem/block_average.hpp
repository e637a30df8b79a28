#pragma once
// Block averages over a strain window (docs/reference/dem_methods.md §4): samples go into equal
// strain blocks (= equal time at a constant rate); the mean uses all samples, the standard
// error of a derived quantity f is the spread of f over the block means / sqrt(blocks).

#include <Eigen/Dense>

#include <functional>
#include <vector>

namespace lode::dem {

class BlockAverager {
 public:
  BlockAverager() = default;
  // `blocks` equal blocks over [begin, end) of the abscissa (strain), `components` values.
  BlockAverager(int blocks, int components, double begin, double end);

  // Adds one sample at abscissa x; samples outside [begin, end) are ignored (returns false).
  bool Add(double x, const Eigen::VectorXd& values);

  int Blocks() const { return blocks_; }
  int Components() const { return components_; }
  long Samples() const;
  // Number of blocks holding at least one sample.
  int FilledBlocks() const;
  // Mean of all samples (zero vector when empty).
  Eigen::VectorXd Mean() const;
  // Means of the non-empty blocks, in order.
  std::vector<Eigen::VectorXd> BlockMeans() const;

  // Standard error of f(mean): sd of f over the block means / sqrt(n_blocks); 0 with < 2
  // blocks.
  double StandardError(const std::function<double(const Eigen::VectorXd&)>& f) const;
  // Per-component standard errors.
  Eigen::VectorXd ComponentStandardErrors() const;

  // Exact state for checkpoints.
  struct State {
    int blocks = 0, components = 0;
    double begin = 0.0, end = 0.0;
    std::vector<double> sums;  // blocks × components, row-major
    std::vector<long> counts;
  };
  State GetState() const;
  void SetState(const State& state);

 private:
  int blocks_ = 0;
  int components_ = 0;
  double begin_ = 0.0, end_ = 0.0;
  std::vector<double> sums_;
  std::vector<long> counts_;
};

// sd(values) / sqrt(n), with the n − 1 estimator; 0 for fewer than two values.
double StandardErrorOfMean(const std::vector<double>& values);

}  // namespace lode::dem
