// Outside C++ consumer of the installed lode::constitutive: load a model file, evaluate the
// law in triaxial compression and extension, check the basic conventions.
#include <lode/constitutive/model_file.hpp>
#include <lode/constitutive/tensorial.hpp>
#include <lode/constitutive/version.hpp>

#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::printf("lode %s\n", std::string(lode::Version()).c_str());
  const auto law = lode::constitutive::MakeTensorialLaw(lode::constitutive::LoadModelFile(argv[1]));
  const double a = 0.01 / std::sqrt(3.0);
  lode::constitutive::Mat3 txc = lode::constitutive::Mat3::Zero(), txe = txc;
  txc.diagonal() << a, a, -2 * a;
  txe.diagonal() << 2 * a, -a, -a;
  const auto c = law.Evaluate(txc, 1.0);
  const auto e = law.Evaluate(txe, 1.0);
  std::printf("mu_TXC %.6f mu_TXE %.6f\n", c.mu, e.mu);
  const bool ok = !lode::constitutive::IsError(c.status) && c.mu > e.mu && e.mu > 0.0 &&
                  std::abs(-c.stress.trace() / 3.0 - 1.0) < 1e-12;
  return ok ? 0 : 1;
}
