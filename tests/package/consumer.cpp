// Uses the installed headers and library: the paper's worked point, secular law set, m = +z.
#include <qbal/evaluation.hpp>

#include <cmath>
#include <cstdio>

int main() {
  qbal::EvaluationRequest rq;
  rq.orbit = {7100e3, 0.05, qbal::units::deg_to_rad(45.0), 0.7, 1.1};
  rq.env.dipole = qbal::DipolePolarity::paper;
  const qbal::Evaluation ev = qbal::evaluate(rq);
  const double q_h = ev.at_lo.q_h.q_C_kg.value();
  std::printf("q_h = %.6e C/kg\n", q_h);
  return std::abs(q_h / 2.480084e-05 - 1.0) < 1e-6 ? 0 : 1;
}
