#include "lode/dem/particles.hpp"

namespace lode::dem {

void Particles::Resize(std::size_t n) {
  id.resize(n);
  radius.resize(n);
  mass.resize(n);
  position.resize(n, Eigen::Vector3d::Zero());
  velocity.resize(n, Eigen::Vector3d::Zero());
  spin.resize(n, Eigen::Vector3d::Zero());
  force.resize(n, Eigen::Vector3d::Zero());
  torque.resize(n, Eigen::Vector3d::Zero());
  image.resize(n, Eigen::Vector3i::Zero());
}

}  // namespace lode::dem
