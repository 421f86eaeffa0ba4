#include "nonlinear/box_loops.hpp"

#include <sstream>

namespace stabilis::soak {
namespace {

std::string Describe(const ParameterBox& box, const ExactVector& p) {
  std::ostringstream out;
  out.precision(10);
  for (std::size_t k = 0; k < box.size(); ++k)
    out << (k ? ", " : "") << box.names[k] << " = " << p[k].to_double();
  return out.str();
}

std::unique_ptr<BoxLoop> LoopAt(const RandomPlant& plant, const model::PlantSpec& spec,
                                const ParameterBox& box, const Loop& nominal, ExactVector p,
                                bool vertex) {
  auto out = std::make_unique<BoxLoop>();
  out->label = std::string(vertex ? "vertex (" : "random point (") + Describe(box, p) + ")";
  out->vertex = vertex;
  std::vector<std::pair<std::string, double>> values;
  for (std::size_t k = 0; k < box.size(); ++k) values.emplace_back(box.names[k], p[k].to_double());
  out->p = std::move(p);
  out->plant = plant.AtParameters(values);
  out->precise = std::make_unique<PrecisePlant>(spec, box.At(out->p));
  Loop loop =
      MakeLoop(out->plant, *out->precise, nominal.x_star, nominal.u_star, nominal.K, nominal.A_C);
  // The stored reading moved by the exact change of A − BK from p₀ to p (file comment).
  const std::size_t n = loop.A_C_true.size();
  Eigen::MatrixXd A_C(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      loop.A_C_stored[i][j] =
          nominal.A_C_stored[i][j] + (loop.A_C_true[i][j] - nominal.A_C_true[i][j]);
      A_C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          loop.A_C_stored[i][j].to_double();
    }
  }
  out->loop = MakeLoop(out->plant, *out->precise, nominal.x_star, nominal.u_star, nominal.K, A_C);
  out->loop.A_C_stored = std::move(loop.A_C_stored);
  return out;
}

}  // namespace

std::vector<std::unique_ptr<BoxLoop>> LoopsOverBox(const RandomPlant& plant,
                                                   const model::PlantSpec& spec,
                                                   const Loop& nominal, int random_points,
                                                   Random& random) {
  std::vector<std::unique_ptr<BoxLoop>> out;
  const ParameterBox box = BoxOf(spec);
  if (box.size() == 0) return out;
  for (ExactVector& v : box.Vertices())
    out.push_back(LoopAt(plant, spec, box, nominal, std::move(v), true));
  for (int point = 0; point < random_points; ++point) {
    ExactVector p;
    for (std::size_t k = 0; k < box.size(); ++k) {
      const numeric q = Exact(random.Uniform(box.lower[k].to_double(), box.upper[k].to_double()));
      // Rounding may put a draw on or beyond an end: the midpoint then (exactly inside).
      p.push_back(box.lower[k] < q && q < box.upper[k] ? q : (box.lower[k] + box.upper[k]) / 2);
    }
    out.push_back(LoopAt(plant, spec, box, nominal, std::move(p), false));
  }
  return out;
}

}  // namespace stabilis::soak
