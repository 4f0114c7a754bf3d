#include "fsi/fem/point_sampler.hpp"

#include "fsi/core/error.hpp"

#include <deal.II/grid/grid_tools.h>

#include <map>
#include <sstream>

namespace fsi::fem {

namespace {

std::pair<dealii::DoFHandler<dim>::active_cell_iterator, dealii::Point<dim>>
locate(const ElasticModel& model, const Vec& x) {
    const dealii::Point<dim> p(x[0], x[1]);
    try {
        auto found = dealii::GridTools::find_active_cell_around_point(model.mapping(),
                                                                      model.dof_handler(), p);
        found.second = dealii::GeometryInfo<dim>::project_to_unit_cell(found.second);
        return found;
    } catch (const std::exception&) {
        std::ostringstream what;
        what << "the point (" << x[0] << ", " << x[1] << ") lies outside the solid's mesh";
        throw core::Error(what.str());
    }
}

} // namespace

PointSampler::PointSampler(const ElasticModel& model,
                           const std::vector<std::vector<std::pair<Vec, double>>>& quadratures) {
    const dealii::FESystem<dim>& fe = model.fe();
    const unsigned int n = fe.n_dofs_per_cell();
    std::vector<DofIndex> local(n);
    for (const auto& quadrature : quadratures) {
        std::map<DofIndex, double> weights; // ordered: deterministic sums
        double volume = 0.0;
        for (const auto& [x, w] : quadrature) {
            const auto found = locate(model, x);
            found.first->get_dof_indices(local);
            for (unsigned int i = 0; i < n; ++i) {
                weights[local[i]] += w * fe.shape_value(i, found.second);
            }
            volume += w;
        }
        Sample sample;
        for (const auto& [dof, w] : weights) {
            sample.dofs.push_back(dof);
            sample.shape_values.push_back(w / volume);
            sample.component.push_back(model.dof_component(dof));
        }
        points_.push_back(std::move(sample));
    }
}

PointSampler::PointSampler(const ElasticModel& model, const std::vector<Vec>& points) {
    const dealii::FESystem<dim>& fe = model.fe();
    const unsigned int n = fe.n_dofs_per_cell();
    points_.reserve(points.size());
    for (const Vec& x : points) {
        const dealii::Point<dim> p(x[0], x[1]);
        std::pair<dealii::DoFHandler<dim>::active_cell_iterator, dealii::Point<dim>> found;
        try {
            found = dealii::GridTools::find_active_cell_around_point(model.mapping(),
                                                                     model.dof_handler(), p);
        } catch (const std::exception&) {
            std::ostringstream what;
            what << "the point (" << x[0] << ", " << x[1] << ") lies outside the solid's mesh";
            throw core::Error(what.str());
        }
        const dealii::Point<dim> unit =
            dealii::GeometryInfo<dim>::project_to_unit_cell(found.second);
        Sample sample;
        sample.dofs.resize(n);
        found.first->get_dof_indices(sample.dofs);
        sample.shape_values.resize(n);
        sample.component.resize(n);
        for (unsigned int i = 0; i < n; ++i) {
            // FE_Q shape functions are the reference ones at the mapped point.
            sample.shape_values[i] = fe.shape_value(i, unit);
            sample.component[i] = fe.system_to_component_index(i).first;
        }
        points_.push_back(std::move(sample));
    }
}

Vec PointSampler::evaluate(const dealii::Vector<double>& field, std::size_t point) const {
    const Sample& s = points_[point];
    Vec value = Vec::Zero();
    for (std::size_t i = 0; i < s.dofs.size(); ++i) {
        value[s.component[i]] += s.shape_values[i] * field(s.dofs[i]);
    }
    return value;
}

void PointSampler::evaluate(const dealii::Vector<double>& field, std::vector<Vec>& values) const {
    values.resize(points_.size());
    for (std::size_t k = 0; k < points_.size(); ++k) {
        values[k] = evaluate(field, k);
    }
}

void PointSampler::distribute(const std::vector<Vec>& forces, dealii::Vector<double>& nodal) const {
    for (std::size_t k = 0; k < points_.size(); ++k) {
        const Sample& s = points_[k];
        for (std::size_t i = 0; i < s.dofs.size(); ++i) {
            nodal(s.dofs[i]) += s.shape_values[i] * forces[k][s.component[i]];
        }
    }
}

} // namespace fsi::fem
