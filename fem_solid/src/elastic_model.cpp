// The finite-element solid: assembly of the internal force and tangent, the mass matrix, and
// the Newton solves of the implicit time steps and of the static problem.
#include "fsi/fem/elastic_model.hpp"

#include "fsi/core/error.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/numerics/matrix_tools.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace fsi::fem {

ElasticModel::ElasticModel(const FemSettings& settings)
    : settings_(settings), material_(make_material(settings.material, settings.plane)),
      fe_(dealii::FE_Q<dim>(static_cast<unsigned int>(settings.degree)), dim) {
    build_mesh(settings_.bodies, settings_.element_size, mesh_);
    dof_handler_.reinit(mesh_);
    dof_handler_.distribute_dofs(fe_);

    dealii::DynamicSparsityPattern pattern(dof_handler_.n_dofs());
    dealii::DoFTools::make_sparsity_pattern(dof_handler_, pattern);
    sparsity_.copy_from(pattern);
    mass_.reinit(sparsity_);
    tangent_.reinit(sparsity_);
    system_.reinit(sparsity_);

    setup_boundaries();
    setup_loads();
    assemble_mass_and_body_force();
    nodal_force_.reinit(dof_handler_.n_dofs());

    const std::size_t n = dof_handler_.n_dofs();
    for (dealii::Vector<double>* v :
         {&state_.displacement, &state_.velocity, &state_.acceleration, &state_.internal_force,
          &state_.external_force, &state_.balance}) {
        v->reinit(n);
    }
    if (settings_.integrator == TimeIntegrator::generalized_alpha) {
        const double rho = settings_.rho_infinity;
        alpha_m_ = (2.0 * rho - 1.0) / (rho + 1.0);
        alpha_f_ = rho / (rho + 1.0);
        gamma_ = 0.5 - alpha_m_ + alpha_f_;
        beta_ = 0.25 * (1.0 - alpha_m_ + alpha_f_) * (1.0 - alpha_m_ + alpha_f_);
    }
}

// M_ij = int rho N_i . N_j dX and the body force b_i = int rho g . N_i dX (both constant).
void ElasticModel::assemble_mass_and_body_force() {
    const dealii::QGauss<dim> quadrature(fe_.degree + 1);
    dealii::FEValues<dim> values(mapping_, fe_, quadrature,
                                 dealii::update_values | dealii::update_JxW_values);
    const unsigned int n = fe_.n_dofs_per_cell();
    dealii::FullMatrix<double> cell_mass(n, n);
    dealii::Vector<double> cell_force(n);
    std::vector<DofIndex> local(n);
    body_force_.reinit(dof_handler_.n_dofs());
    const double rho = material_.density;
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
        values.reinit(cell);
        cell->get_dof_indices(local);
        cell_mass = 0.0;
        cell_force = 0.0;
        for (unsigned int q = 0; q < quadrature.size(); ++q) {
            for (unsigned int i = 0; i < n; ++i) {
                const unsigned int ci = fe_.system_to_component_index(i).first;
                const double Ni = values.shape_value(i, q) * values.JxW(q);
                cell_force(i) += rho * settings_.body_acceleration[ci] * Ni;
                for (unsigned int j = 0; j < n; ++j) {
                    if (fe_.system_to_component_index(j).first == ci) {
                        cell_mass(i, j) += rho * Ni * values.shape_value(j, q);
                    }
                }
            }
        }
        for (unsigned int i = 0; i < n; ++i) {
            body_force_(local[i]) += cell_force(i);
            for (unsigned int j = 0; j < n; ++j) {
                mass_.add(local[i], local[j], cell_mass(i, j));
            }
        }
    }
}

double ElasticModel::assemble(const dealii::Vector<double>& u,
                              dealii::Vector<double>* internal_force,
                              dealii::SparseMatrix<double>* tangent) const {
    const dealii::QGauss<dim> quadrature(fe_.degree + 1);
    dealii::FEValues<dim> values(mapping_, fe_, quadrature,
                                 dealii::update_gradients | dealii::update_JxW_values);
    const unsigned int n = fe_.n_dofs_per_cell();
    dealii::FullMatrix<double> cell_tangent(n, n);
    dealii::Vector<double> cell_force(n);
    std::vector<DofIndex> local(n);
    // Grad N_i as a 2x2 tensor (only row c_i is non-zero), per shape function.
    std::vector<dealii::Tensor<2, dim>> grad_N(n);
    std::vector<dealii::Tensor<2, dim>> dP(n);
    if (internal_force) {
        internal_force->reinit(dof_handler_.n_dofs());
    }
    if (tangent) {
        *tangent = 0.0;
    }
    double energy = 0.0;
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
        values.reinit(cell);
        cell->get_dof_indices(local);
        cell_tangent = 0.0;
        cell_force = 0.0;
        for (unsigned int q = 0; q < quadrature.size(); ++q) {
            dealii::Tensor<2, dim> H; // Grad u
            for (unsigned int i = 0; i < n; ++i) {
                const unsigned int c = fe_.system_to_component_index(i).first;
                grad_N[i] = 0.0;
                grad_N[i][c] = values.shape_grad(i, q);
                H += u(local[i]) * grad_N[i];
            }
            const StressState s = stress_state(material_, H);
            const double JxW = values.JxW(q);
            energy += s.energy_density * JxW;
            for (unsigned int i = 0; i < n; ++i) {
                cell_force(i) += dealii::scalar_product(s.P, grad_N[i]) * JxW;
            }
            if (!tangent) {
                continue;
            }
            for (unsigned int j = 0; j < n; ++j) {
                dP[j] = stress_increment(material_, s, grad_N[j]);
            }
            for (unsigned int i = 0; i < n; ++i) {
                for (unsigned int j = 0; j < n; ++j) {
                    cell_tangent(i, j) += dealii::scalar_product(grad_N[i], dP[j]) * JxW;
                }
            }
        }
        for (unsigned int i = 0; i < n; ++i) {
            if (internal_force) {
                (*internal_force)(local[i]) += cell_force(i);
            }
            if (tangent) {
                for (unsigned int j = 0; j < n; ++j) {
                    tangent->add(local[i], local[j], cell_tangent(i, j));
                }
            }
        }
    }
    return energy;
}

namespace {
double ramp(double t, double ramp_time) {
    return ramp_time > 0.0 ? std::min(1.0, t / ramp_time) : 1.0;
}
} // namespace

void ElasticModel::external_force(double t, dealii::Vector<double>& force) const {
    force = body_force_;
    for (const RampedLoad& load : loads_) {
        force.add(ramp(t, load.ramp_time), load.force);
    }
    force += nodal_force_;
}

void ElasticModel::scaled_external_force(double load_factor, dealii::Vector<double>& force) const {
    force = body_force_;
    for (const RampedLoad& load : loads_) {
        force += load.force;
    }
    force += nodal_force_;
    force *= load_factor;
}

std::map<DofIndex, double> ElasticModel::prescribed_values(double t, double load_factor) const {
    std::map<DofIndex, double> values;
    for (const Prescribed& p : prescribed_) {
        values[p.dof] = load_factor * ramp(t, p.ramp_time) * p.target;
    }
    return values;
}

void ElasticModel::set_nodal_force(const dealii::Vector<double>& force) {
    nodal_force_ = force;
}

double ElasticModel::free_norm(const dealii::Vector<double>& v) const {
    double sum = 0.0;
    for (DofIndex i = 0; i < v.size(); ++i) {
        if (!is_prescribed_[i]) {
            sum += v(i) * v(i);
        }
    }
    return std::sqrt(sum);
}

void ElasticModel::solve_linear(double mass_coefficient, double stiffness_coefficient,
                                const dealii::Vector<double>& residual,
                                dealii::Vector<double>& increment) {
    // The linear material has a constant J for a constant dt: factorise it once.
    const bool reuse = factorised_ && !material_.finite_strain &&
                       mass_coefficient == factor_mass_ &&
                       stiffness_coefficient == factor_stiffness_;
    dealii::Vector<double> rhs(residual);
    rhs *= -1.0;
    std::map<DofIndex, double> zero;
    for (const Prescribed& p : prescribed_) {
        zero[p.dof] = 0.0;
    }
    increment.reinit(residual.size());
    if (!reuse) {
        system_.copy_from(tangent_);
        system_ *= stiffness_coefficient;
        system_.add(mass_coefficient, mass_);
        dealii::MatrixTools::apply_boundary_values(zero, system_, increment, rhs, true);
        solver_.initialize(system_);
        factorised_ = true;
        factor_mass_ = mass_coefficient;
        factor_stiffness_ = stiffness_coefficient;
    } else {
        // Same elimination of the prescribed rows as apply_boundary_values (zero values).
        for (const Prescribed& p : prescribed_) {
            rhs(p.dof) = 0.0;
        }
    }
    solver_.vmult(increment, rhs);
    for (const Prescribed& p : prescribed_) {
        increment(p.dof) = 0.0;
    }
}

void ElasticModel::initialize_dynamics() {
    State& s = state_;
    for (const auto& [dof, value] : prescribed_values(s.time, 1.0)) {
        s.displacement(dof) = value;
    }
    assemble(s.displacement, &s.internal_force, nullptr);
    external_force(s.time, s.external_force);
    // M a0 = f_ext - f_int on the free dofs, a0 = 0 on the prescribed ones (M factorised once).
    if (!mass_factorised_) {
        dealii::SparseMatrix<double> mass(sparsity_);
        mass.copy_from(mass_);
        std::map<DofIndex, double> zero;
        for (const Prescribed& p : prescribed_) {
            zero[p.dof] = 0.0;
        }
        dealii::Vector<double> x(dof_count()), b(dof_count());
        dealii::MatrixTools::apply_boundary_values(zero, mass, x, b, true);
        mass_solver_.initialize(mass);
        mass_factorised_ = true;
    }
    dealii::Vector<double> rhs(s.external_force);
    rhs -= s.internal_force;
    for (const Prescribed& p : prescribed_) {
        rhs(p.dof) = 0.0;
    }
    mass_solver_.vmult(s.acceleration, rhs);
    for (const Prescribed& p : prescribed_) {
        s.acceleration(p.dof) = 0.0;
    }
    mass_.vmult(s.balance, s.acceleration);
    s.balance += s.internal_force;
    s.balance -= s.external_force;
}

void ElasticModel::step(double dt) {
    State& s = state_;
    const State old = s;
    const double t_new = old.time + dt;
    dealii::Vector<double> f_ext_new(dof_count());
    external_force(t_new, f_ext_new);
    dealii::Vector<double> f_ext_alpha(f_ext_new);
    f_ext_alpha.sadd(1.0 - alpha_f_, alpha_f_, old.external_force);

    // Predictor: constant acceleration, then the prescribed values at t_new.
    s.displacement = old.displacement;
    s.displacement.add(dt, old.velocity, 0.5 * dt * dt, old.acceleration);
    for (const auto& [dof, value] : prescribed_values(t_new, 1.0)) {
        s.displacement(dof) = value;
    }
    const double c_mass = (1.0 - alpha_m_) / (beta_ * dt * dt);
    dealii::Vector<double> inertia(dof_count()), residual(dof_count()), increment;
    bool converged = false;
    double norm = 0.0, scale = 0.0;
    double increment_norm = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration <= settings_.max_iterations; ++iteration) {
        // a_{n+1} from the Newmark relation, then the alpha-level balance.
        s.acceleration = s.displacement;
        s.acceleration -= old.displacement;
        s.acceleration.add(-dt, old.velocity);
        s.acceleration *= 1.0 / (beta_ * dt * dt);
        s.acceleration.add(-(0.5 / beta_ - 1.0), old.acceleration);
        dealii::Vector<double> a_alpha(s.acceleration);
        a_alpha.sadd(1.0 - alpha_m_, alpha_m_, old.acceleration);
        assemble(s.displacement, &s.internal_force, &tangent_);
        mass_.vmult(inertia, a_alpha);
        residual = inertia;
        residual.add(1.0 - alpha_f_, s.internal_force, alpha_f_, old.internal_force);
        residual -= f_ext_alpha;
        norm = free_norm(residual);
        scale = std::max({f_ext_alpha.l2_norm(), s.internal_force.l2_norm(), inertia.l2_norm()});
        last_iterations_ = iteration;
        dealii::Vector<double> change(s.displacement);
        change -= old.displacement;
        if (norm <= settings_.tolerance * scale || scale == 0.0 ||
            increment_norm <= settings_.tolerance * change.l2_norm()) {
            converged = true;
            break;
        }
        if (iteration == settings_.max_iterations || !std::isfinite(norm)) {
            break;
        }
        solve_linear(c_mass, 1.0 - alpha_f_, residual, increment);
        s.displacement += increment;
        increment_norm = increment.l2_norm();
    }
    if (!converged) {
        s = old;
        std::ostringstream what;
        what << "fem_solid: Newton did not converge in step " << old.steps + 1 << " (t = " << t_new
             << " s, dt = " << dt << " s): residual " << norm << " after "
             << settings_.max_iterations << " iterations, above tolerance " << settings_.tolerance
             << " x force scale " << scale
             << "; reduce [solid.fem] time_step or raise max_iterations";
        throw core::SimulationError(what.str());
    }
    s.velocity = old.velocity;
    s.velocity.add(dt * (1.0 - gamma_), old.acceleration, dt * gamma_, s.acceleration);
    s.balance = residual;
    s.external_force = f_ext_new;
    // Work of the loads, trapezoidal in time: 1/2 (f_n + f_{n+1}) . (u_{n+1} - u_n).
    dealii::Vector<double> du(s.displacement);
    du -= old.displacement;
    dealii::Vector<double> f_mean(f_ext_new);
    f_mean += old.external_force;
    s.external_work += 0.5 * (f_mean * du);
    s.time = t_new;
    ++s.steps;
}

void ElasticModel::solve_static(double load_factor, double time) {
    State& s = state_;
    dealii::Vector<double> f_ext(dof_count()), residual(dof_count()), increment;
    scaled_external_force(load_factor, f_ext);
    for (const auto& [dof, value] : prescribed_values(1e300, load_factor)) {
        s.displacement(dof) = value;
    }
    bool converged = false;
    double norm = 0.0, scale = 0.0;
    double increment_norm = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration <= settings_.max_iterations; ++iteration) {
        assemble(s.displacement, &s.internal_force, &tangent_);
        residual = s.internal_force;
        residual -= f_ext;
        norm = free_norm(residual);
        scale = std::max(f_ext.l2_norm(), s.internal_force.l2_norm());
        last_iterations_ = iteration;
        if (norm <= settings_.tolerance * scale || scale == 0.0 ||
            increment_norm <= settings_.tolerance * s.displacement.l2_norm()) {
            converged = true;
            break;
        }
        if (iteration == settings_.max_iterations || !std::isfinite(norm)) {
            break;
        }
        solve_linear(0.0, 1.0, residual, increment);
        s.displacement += increment;
        increment_norm = increment.l2_norm();
    }
    if (!converged) {
        std::ostringstream what;
        what << "fem_solid: Newton did not converge at load factor " << load_factor << ": residual "
             << norm << " after " << settings_.max_iterations << " iterations, above tolerance "
             << settings_.tolerance << " x force scale " << scale
             << "; raise [solid.fem] load_steps or max_iterations";
        throw core::SimulationError(what.str());
    }
    s.balance = residual;
    s.external_work = f_ext * s.displacement; // of the final load (not a path integral)
    s.external_force = f_ext;
    s.time = time;
    ++s.steps;
}

dealii::Tensor<1, dim> ElasticModel::reaction(const std::vector<DofIndex>& dofs) const {
    dealii::Tensor<1, dim> sum;
    for (DofIndex i : dofs) {
        sum[dof_component_[i]] += state_.balance(i);
    }
    return sum;
}

Energies ElasticModel::energies() const {
    Energies e;
    e.strain = assemble(state_.displacement, nullptr, nullptr);
    dealii::Vector<double> Mv(dof_count());
    mass_.vmult(Mv, state_.velocity);
    e.kinetic = 0.5 * (state_.velocity * Mv);
    e.external_work = state_.external_work;
    return e;
}

} // namespace fsi::fem
