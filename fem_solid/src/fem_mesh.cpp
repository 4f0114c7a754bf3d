// Discretisation of the finite-element solid: the mesh of the body boxes, the nodes of the
// boundary boxes, and the load vectors of surface tractions and point loads.
#include "fsi/fem/elastic_model.hpp"

#include "fsi/core/error.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace fsi::fem {

namespace {

std::string box_text(const BoxSettings& box) {
    std::ostringstream s;
    s << "[" << box.lower[0] << ", " << box.lower[1] << "] - [" << box.upper[0] << ", "
      << box.upper[1] << "]";
    return s.str();
}

bool inside(const BoxSettings& box, const dealii::Point<dim>& p, double tolerance) {
    for (int d = 0; d < dim; ++d) {
        if (p[d] < box.lower[d] - tolerance || p[d] > box.upper[d] + tolerance) {
            return false;
        }
    }
    return true;
}

double overlap_area(const BoxSettings& a, const BoxSettings& b) {
    double area = 1.0;
    for (int d = 0; d < dim; ++d) {
        area *= std::max(0.0, std::min(a.upper[d], b.upper[d]) - std::max(a.lower[d], b.lower[d]));
    }
    return area;
}

// Outward unit normal of face `face` (0: -x, 1: +x, 2: -y, 3: +y) of an axis-aligned quad.
dealii::Tensor<1, dim> face_normal(unsigned int face) {
    dealii::Tensor<1, dim> n;
    n[face / 2] = face % 2 == 0 ? -1.0 : 1.0;
    return n;
}

} // namespace

void build_mesh(const std::vector<BodySettings>& bodies, double element_size,
                dealii::Triangulation<dim>& mesh) {
    std::vector<dealii::Triangulation<dim>> pieces(bodies.size());
    for (std::size_t b = 0; b < bodies.size(); ++b) {
        const BoxSettings& box = bodies[b].box;
        std::vector<unsigned int> repetitions(dim);
        for (int d = 0; d < dim; ++d) {
            const double cells = std::round((box.upper[d] - box.lower[d]) / element_size);
            repetitions[d] = static_cast<unsigned int>(std::max(1.0, cells));
        }
        dealii::GridGenerator::subdivided_hyper_rectangle(
            pieces[b], repetitions, dealii::Point<dim>(box.lower[0], box.lower[1]),
            dealii::Point<dim>(box.upper[0], box.upper[1]));
        for (std::size_t other = 0; other < b; ++other) {
            const double area = overlap_area(box, bodies[other].box);
            if (area > 1e-12 * element_size * element_size) {
                fail_setting(bodies[b].table, "lower",
                             "the box " + box_text(box) + " overlaps solid.body[" +
                                 std::to_string(other) + "] " + box_text(bodies[other].box) +
                                 "; bodies must only touch");
            }
        }
    }
    if (pieces.size() == 1) {
        mesh.copy_triangulation(pieces.front());
    } else {
        std::vector<const dealii::Triangulation<dim>*> pointers;
        for (const auto& piece : pieces) {
            pointers.push_back(&piece);
        }
        dealii::GridGenerator::merge_triangulations(pointers, mesh, 1e-6 * element_size);
    }
    // Conformity: a boundary face of the merged mesh whose outside lies in another body is a
    // contact between boxes whose nodes did not coincide (not merged: a crack in the body).
    for (const auto& cell : mesh.active_cell_iterators()) {
        for (unsigned int f = 0; f < dealii::GeometryInfo<dim>::faces_per_cell; ++f) {
            if (!cell->face(f)->at_boundary()) {
                continue;
            }
            const dealii::Point<dim> outside =
                cell->face(f)->center() + 0.25 * cell->face(f)->diameter() * face_normal(f);
            for (std::size_t b = 0; b < bodies.size(); ++b) {
                if (inside(bodies[b].box, outside, -1e-9 * element_size)) {
                    std::ostringstream what;
                    what << "touches another body at (" << cell->face(f)->center()
                         << ") without shared nodes: the boxes' meshes of element_size "
                         << element_size
                         << " m do not match along the common edge (make the box sizes and "
                            "offsets multiples of element_size)";
                    fail_setting(bodies[b].table, "lower", what.str());
                }
            }
        }
    }
}

std::vector<DofIndex> ElasticModel::constrained_dofs_in(const BoxSettings& box) const {
    const double tolerance = 1e-9 * settings_.element_size;
    std::vector<DofIndex> dofs;
    for (DofIndex i = 0; i < dof_handler_.n_dofs(); ++i) {
        if (is_prescribed_[i] && inside(box, support_points_[i], tolerance)) {
            dofs.push_back(i);
        }
    }
    return dofs;
}

void ElasticModel::setup_boundaries() {
    support_points_.resize(dof_handler_.n_dofs());
    dealii::DoFTools::map_dofs_to_support_points(mapping_, dof_handler_, support_points_);
    std::vector<unsigned int> component(dof_handler_.n_dofs(), 0);
    std::vector<DofIndex> local(fe_.n_dofs_per_cell());
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
        cell->get_dof_indices(local);
        for (unsigned int i = 0; i < local.size(); ++i) {
            component[local[i]] = fe_.system_to_component_index(i).first;
        }
    }
    // Later boundaries override earlier ones on shared nodes.
    std::map<DofIndex, Prescribed> by_dof;
    const double tolerance = 1e-9 * settings_.element_size;
    for (const BoundarySettings& bc : settings_.boundaries) {
        std::size_t count = 0;
        for (DofIndex i = 0; i < dof_handler_.n_dofs(); ++i) {
            const dealii::Point<dim>& p = support_points_[i];
            if (!inside(bc.box, p, tolerance)) {
                continue;
            }
            ++count;
            double target = 0.0;
            if (bc.type == BoundarySettings::Type::displacement) {
                const Vec x(p[0], p[1]);
                target = component[i] == 0 ? bc.ux(x) : bc.uy(x);
            }
            by_dof[i] = Prescribed{i, target, bc.ramp_time};
        }
        if (count == 0) {
            fail_setting(bc.table, "lower",
                         "the box " + box_text(bc.box) + " contains no node of the mesh");
        }
    }
    is_prescribed_.assign(dof_handler_.n_dofs(), false);
    for (const auto& [dof, p] : by_dof) {
        prescribed_.push_back(p);
        is_prescribed_[dof] = true;
    }
    dof_component_ = std::move(component);
}

// Surface tractions (dead loads on the reference faces) and point loads, each scaled so that
// its resultant is exactly the given total force.
void ElasticModel::setup_loads() {
    const dealii::QGauss<dim - 1> face_quadrature(fe_.degree + 1);
    dealii::FEFaceValues<dim> face_values(mapping_, fe_, face_quadrature,
                                          dealii::update_values | dealii::update_JxW_values |
                                              dealii::update_quadrature_points);
    std::vector<DofIndex> local(fe_.n_dofs_per_cell());
    const double tolerance = 1e-9 * settings_.element_size;
    for (const LoadSettings& load : settings_.loads) {
        RampedLoad ramped{dealii::Vector<double>(dof_handler_.n_dofs()), load.ramp_time};
        if (load.type == LoadSettings::Type::point) {
            // Both components on the node nearest to the position.
            DofIndex best = 0;
            double best_distance = std::numeric_limits<double>::infinity();
            const dealii::Point<dim> x(load.position[0], load.position[1]);
            for (DofIndex i = 0; i < dof_handler_.n_dofs(); ++i) {
                const double d = support_points_[i].distance(x);
                if (dof_component_[i] == 0 && d < best_distance) {
                    best_distance = d;
                    best = i;
                }
            }
            for (DofIndex i = 0; i < dof_handler_.n_dofs(); ++i) {
                if (support_points_[i].distance(support_points_[best]) < tolerance) {
                    ramped.force[i] = load.force[dof_component_[i]];
                }
            }
            loads_.push_back(std::move(ramped));
            continue;
        }
        const int tangent = 1 - load.face_axis;
        const double centre = 0.5 * (load.box.lower[tangent] + load.box.upper[tangent]);
        const double half = 0.5 * (load.box.upper[tangent] - load.box.lower[tangent]);
        auto weight = [&](const dealii::Point<dim>& p) {
            if (!load.parabolic) {
                return 1.0;
            }
            const double s = (p[tangent] - centre) / half;
            return std::max(0.0, 1.0 - s * s);
        };
        // First pass: the integral of the weight over the selected faces; second: the loads.
        double total_weight = 0.0;
        for (int pass = 0; pass < 2; ++pass) {
            for (const auto& cell : dof_handler_.active_cell_iterators()) {
                for (unsigned int f = 0; f < dealii::GeometryInfo<dim>::faces_per_cell; ++f) {
                    const dealii::Tensor<1, dim> n = face_normal(f);
                    if (!cell->face(f)->at_boundary() || n[load.face_axis] != load.face_sign ||
                        !inside(load.box, cell->face(f)->center(), tolerance)) {
                        continue;
                    }
                    face_values.reinit(cell, f);
                    cell->get_dof_indices(local);
                    for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
                        const double w =
                            weight(face_values.quadrature_point(q)) * face_values.JxW(q);
                        if (pass == 0) {
                            total_weight += w;
                            continue;
                        }
                        for (unsigned int i = 0; i < fe_.n_dofs_per_cell(); ++i) {
                            const unsigned int c = fe_.system_to_component_index(i).first;
                            ramped.force[local[i]] +=
                                load.force[c] * w / total_weight * face_values.shape_value(i, q);
                        }
                    }
                }
            }
            if (!(total_weight > 0.0)) {
                fail_setting(load.table, "lower",
                             "no boundary face facing the outer_face direction has its centre "
                             "inside the box " +
                                 box_text(load.box));
            }
        }
        loads_.push_back(std::move(ramped));
    }
}

} // namespace fsi::fem
