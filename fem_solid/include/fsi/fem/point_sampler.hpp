#pragma once
// Finite-element interpolation at fixed points of the reference configuration, and its
// transpose: point forces to nodal forces.
//
//   u(X_s) = sum_i N_i(X_s) u_i          (evaluate)
//   f_i    = sum_s N_i(X_s) . f_s        (distribute)
//
// with the same shape values, so that the nodal forces have the resultant of the point forces
// (sum_i N_i = 1) and do the same virtual work on any nodal displacement u:
// sum_i f_i u_i = sum_s f_s . u(X_s). The cell and reference-cell coordinates of each point
// are found once (GridTools::find_active_cell_around_point).

#include "fsi/fem/elastic_model.hpp"

#include <vector>

namespace fsi::fem {

class PointSampler {
  public:
    // Throws core::Error naming the point if one lies outside the mesh.
    PointSampler(const ElasticModel& model, const std::vector<Vec>& points);
    // Cell averages instead of point values: sample s stands for the region its quadrature
    // (position, weight) covers, N_i(X_s) replaced by (1/V_s) int N_i dX over it (V_s the sum
    // of its weights). The same identities hold; a uniform load density becomes exactly the
    // consistent nodal load.
    PointSampler(const ElasticModel& model,
                 const std::vector<std::vector<std::pair<Vec, double>>>& quadratures);

    std::size_t size() const { return points_.size(); }
    // values[s] = sum_i N_i(X_s) field_i (a displacement-like nodal vector).
    void evaluate(const dealii::Vector<double>& field, std::vector<Vec>& values) const;
    Vec evaluate(const dealii::Vector<double>& field, std::size_t point) const;
    // nodal += sum_s N_i(X_s) forces[s].
    void distribute(const std::vector<Vec>& forces, dealii::Vector<double>& nodal) const;

  private:
    struct Sample {
        std::vector<DofIndex> dofs;          // of the cell that holds the point
        std::vector<double> shape_values;    // N_i(X_s), per cell dof
        std::vector<unsigned int> component; // displacement component of each cell dof
    };
    std::vector<Sample> points_;
};

} // namespace fsi::fem
