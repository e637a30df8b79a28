// Block averaging: steady-state means and their standard errors (docs/reference/dem_methods.md §4).
#include "lode/dem/block_average.hpp"

#include <cmath>
#include <stdexcept>

namespace lode::dem {

BlockAverager::BlockAverager(int blocks, int components, double begin, double end)
    : blocks_(blocks), components_(components), begin_(begin), end_(end) {
  if (blocks < 1 || components < 1 || !(end > begin)) {
    throw std::invalid_argument("BlockAverager: need blocks >= 1, components >= 1, end > begin");
  }
  sums_.assign(static_cast<size_t>(blocks) * components, 0.0);
  counts_.assign(static_cast<size_t>(blocks), 0);
}

bool BlockAverager::Add(double x, const Eigen::VectorXd& values) {
  if (!(x >= begin_ && x < end_) || values.size() != components_) return false;
  int b = static_cast<int>((x - begin_) / (end_ - begin_) * blocks_);
  if (b >= blocks_) b = blocks_ - 1;
  double* row = &sums_[static_cast<size_t>(b) * components_];
  for (int c = 0; c < components_; ++c) row[c] += values[c];
  ++counts_[static_cast<size_t>(b)];
  return true;
}

long BlockAverager::Samples() const {
  long n = 0;
  for (long c : counts_) n += c;
  return n;
}

int BlockAverager::FilledBlocks() const {
  int n = 0;
  for (long c : counts_) n += c > 0 ? 1 : 0;
  return n;
}

Eigen::VectorXd BlockAverager::Mean() const {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(components_);
  const long n = Samples();
  if (n == 0) return mean;
  for (int b = 0; b < blocks_; ++b) {
    for (int c = 0; c < components_; ++c)
      mean[c] += sums_[static_cast<size_t>(b) * components_ + c];
  }
  return mean / static_cast<double>(n);
}

std::vector<Eigen::VectorXd> BlockAverager::BlockMeans() const {
  std::vector<Eigen::VectorXd> out;
  for (int b = 0; b < blocks_; ++b) {
    const long n = counts_[static_cast<size_t>(b)];
    if (n == 0) continue;
    Eigen::VectorXd m(components_);
    for (int c = 0; c < components_; ++c) {
      m[c] = sums_[static_cast<size_t>(b) * components_ + c] / static_cast<double>(n);
    }
    out.push_back(m);
  }
  return out;
}

double BlockAverager::StandardError(const std::function<double(const Eigen::VectorXd&)>& f) const {
  std::vector<double> values;
  for (const auto& m : BlockMeans()) values.push_back(f(m));
  return StandardErrorOfMean(values);
}

Eigen::VectorXd BlockAverager::ComponentStandardErrors() const {
  Eigen::VectorXd se(components_);
  for (int c = 0; c < components_; ++c) {
    se[c] = StandardError([c](const Eigen::VectorXd& m) { return m[c]; });
  }
  return se;
}

BlockAverager::State BlockAverager::GetState() const {
  return State{blocks_, components_, begin_, end_, sums_, counts_};
}

void BlockAverager::SetState(const State& s) {
  if (s.sums.size() != static_cast<size_t>(s.blocks) * s.components ||
      s.counts.size() != static_cast<size_t>(s.blocks)) {
    throw std::invalid_argument("BlockAverager: inconsistent state");
  }
  blocks_ = s.blocks;
  components_ = s.components;
  begin_ = s.begin;
  end_ = s.end;
  sums_ = s.sums;
  counts_ = s.counts;
}

double StandardErrorOfMean(const std::vector<double>& values) {
  const size_t n = values.size();
  if (n < 2) return 0.0;
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(n);
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

}  // namespace lode::dem
