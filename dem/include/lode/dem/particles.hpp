#pragma once
// Particle storage, structure of arrays (one array per quantity; 3-vectors packed per particle
// because the pair kernel gathers all three components of a neighbour at once).

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace lode::dem {

using Vec3Array = std::vector<Eigen::Vector3d>;

struct Particles {
  std::vector<std::int64_t> id;  // stable identity (LAMMPS atom id on import), survives sorting
  std::vector<double> radius;    // R = d/2
  std::vector<double> mass;      // m = rho pi d^3 / 6
  Vec3Array position;            // flow-frame Cartesian; wrapped into the cell at list rebuilds
  Vec3Array velocity;            // PECULIAR velocity c = v - L x (streaming part removed)
  Vec3Array spin;                // angular velocity omega (lab; the flow frame never rotates)
  Vec3Array force;               // total force of the last force evaluation
  Vec3Array torque;              // total torque of the last force evaluation
  std::vector<Eigen::Vector3i> image;  // unwrapped position = position + H image

  std::size_t Size() const { return id.size(); }
  void Resize(std::size_t n);
};

}  // namespace lode::dem
