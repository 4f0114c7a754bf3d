#pragma once
// The finite-element solid: discretisation, model and time stepping (docs/fem_solid.md).
//
// Discretisation: the [[solid.body]] boxes meshed with quadrilaterals of about element_size
// (GridGenerator::subdivided_hyper_rectangle), merged into one conforming mesh; continuous
// Lagrange elements Q1 or Q2 for both displacement components; Gauss quadrature with
// degree + 1 points per direction.
//
// Model (total Lagrangian, per unit thickness): find u with
//     M a + f_int(u) = f_ext(t),   f_int_i = int_Omega0 P(Grad u) : Grad N_i dX,
//     M_ij = int rho N_i . N_j dX (consistent mass),  f_ext = body force + surface tractions +
//     nodal loads (point loads, coupling forces); u prescribed on the nodes of the
//     boundary boxes (clamp: 0; displacement: the polynomial field, ramped).
//
// Time stepping: generalized-alpha (Chung & Hulbert 1993) in the form
//     M a_{n+1-am} + (1 - af) f_int(u_{n+1}) + af f_int(u_n) = f_ext(t_{n+1-af}),
//     u_{n+1} = u_n + dt v_n + dt^2 ((1/2 - beta) a_n + beta a_{n+1}),
//     v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1}),
// am = (2 rho_inf - 1)/(rho_inf + 1), af = rho_inf/(rho_inf + 1), gamma = 1/2 - am + af,
// beta = (1 - am + af)^2 / 4; Newmark average acceleration is am = af = 0, beta = 1/4,
// gamma = 1/2. Each step is solved by Newton's method with the consistent tangent
//     J = (1 - am)/(beta dt^2) M + (1 - af) K(u),
// a direct sparse solver (UMFPACK) for each linear system, and stops when the residual on the
// free degrees of freedom is below tolerance * (the largest of |f_ext|, |f_int|, |M a|), or
// when the last Newton correction is below tolerance * the step's displacement change (the
// residual then sits at round-off, e.g. under the first tiny loads of a coupled run); failing
// both in max_iterations it throws core::SimulationError.
// Static analysis: f_int(u) = lambda f_ext with the load factor lambda in load_steps
// increments (prescribed displacements scaled alike), Newton in each.

#include "fsi/fem/fem_settings.hpp"
#include "fsi/fem/material.hpp"

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace fsi::fem {

using DofIndex = dealii::types::global_dof_index;

// Mesh of the [[solid.body]] boxes: one subdivided rectangle per box, merged where boxes share
// nodes. Throws core::ConfigError for overlapping boxes and for boxes that touch without
// shared nodes (element_size does not fit both).
void build_mesh(const std::vector<BodySettings>& bodies, double element_size,
                dealii::Triangulation<dim>& mesh);

struct Energies {
    double strain = 0.0;        // [J/m] int psi dX
    double kinetic = 0.0;       // [J/m] 1/2 v . M v
    double external_work = 0.0; // [J/m] work of the loads (body, surface, nodal, coupling)
};

class ElasticModel {
  public:
    explicit ElasticModel(const FemSettings& settings);

    // --- discretisation ---------------------------------------------------------------
    const dealii::Triangulation<dim>& mesh() const { return mesh_; }
    const dealii::DoFHandler<dim>& dof_handler() const { return dof_handler_; }
    const dealii::FESystem<dim>& fe() const { return fe_; }
    const dealii::MappingQ1<dim>& mapping() const { return mapping_; }
    const Material& material() const { return material_; }
    const FemSettings& settings() const { return settings_; }
    std::size_t dof_count() const { return dof_handler_.n_dofs(); }
    // Degrees of freedom with a prescribed value, and those among them whose node lies in box.
    std::vector<DofIndex> constrained_dofs_in(const BoxSettings& box) const;
    const dealii::Point<dim>& support_point(DofIndex i) const { return support_points_[i]; }
    unsigned int dof_component(DofIndex i) const { return dof_component_[i]; }
    bool is_prescribed(DofIndex i) const { return is_prescribed_[i]; }

    // --- state ------------------------------------------------------------------------
    struct State {
        dealii::Vector<double> displacement, velocity, acceleration;
        dealii::Vector<double> internal_force, external_force, balance;
        double time = 0.0;
        std::int64_t steps = 0;
        double external_work = 0.0;
    };
    const dealii::Vector<double>& displacement() const { return state_.displacement; }
    const dealii::Vector<double>& velocity() const { return state_.velocity; }
    const dealii::Vector<double>& acceleration() const { return state_.acceleration; }
    double time() const { return state_.time; }
    std::int64_t step_count() const { return state_.steps; }
    int last_iterations() const { return last_iterations_; }
    const State& state() const { return state_; }
    void restore(const State& state) { state_ = state; }

    // --- time stepping ----------------------------------------------------------------
    // Nodal forces added to f_ext from now on (the coupling forces of a window) [N/m].
    void set_nodal_force(const dealii::Vector<double>& force);
    // Dynamic: the acceleration at the current time from M a = f_ext(t) - f_int(u) (call once
    // first, and again when the loads jump, e.g. at a coupling window's new forces: a load
    // constant over a step then moves the body exactly as the trapezoidal rule integrates it).
    void initialize_dynamics();
    // Dynamic: one implicit step t -> t + dt.
    void step(double dt);
    // Static: equilibrium under load_factor x (loads, prescribed displacements), from the
    // current displacement as initial guess; sets time to `time`.
    void solve_static(double load_factor, double time);

    // --- quantities -------------------------------------------------------------------
    // Force the supports exert on the body at their nodes: the balance M a + f_int - f_ext
    // of the last solve (generalized-alpha: at t_{n+1-af}) summed over `dofs`, per component.
    dealii::Tensor<1, dim> reaction(const std::vector<DofIndex>& dofs) const;
    Energies energies() const;

    // --- building blocks (tests) ------------------------------------------------------
    // f_int(u) (if internal_force), the tangent K(u) (if tangent), and returns int psi dX.
    double assemble(const dealii::Vector<double>& u, dealii::Vector<double>* internal_force,
                    dealii::SparseMatrix<double>* tangent) const;
    // f_ext at time t (ramps) or, static, at a load factor (ramps ignored).
    void external_force(double t, dealii::Vector<double>& force) const;
    void scaled_external_force(double load_factor, dealii::Vector<double>& force) const;
    const dealii::SparsityPattern& sparsity() const { return sparsity_; }
    const dealii::SparseMatrix<double>& mass_matrix() const { return mass_; }
    void set_displacement(const dealii::Vector<double>& u) { state_.displacement = u; }

  private:
    struct Prescribed {
        DofIndex dof;
        double target; // [m] full value
        double ramp_time;
    };
    void setup_boundaries();
    void setup_loads();
    void assemble_mass_and_body_force();
    std::map<DofIndex, double> prescribed_values(double t, double load_factor) const;
    // Solve J du = -residual with du = 0 on the prescribed dofs; J = c_mass M + c_stiff K.
    void solve_linear(double mass_coefficient, double stiffness_coefficient,
                      const dealii::Vector<double>& residual, dealii::Vector<double>& increment);
    double free_norm(const dealii::Vector<double>& v) const;

    FemSettings settings_;
    Material material_;
    dealii::Triangulation<dim> mesh_;
    dealii::FESystem<dim> fe_;
    dealii::MappingQ1<dim> mapping_;
    dealii::DoFHandler<dim> dof_handler_;
    dealii::SparsityPattern sparsity_;
    dealii::SparseMatrix<double> mass_, tangent_, system_;
    dealii::SparseDirectUMFPACK solver_, mass_solver_;
    bool mass_factorised_ = false;
    bool factorised_ = false; // solver_ holds the factors of the current J
    double factor_mass_ = 0.0, factor_stiffness_ = 0.0;
    std::vector<Prescribed> prescribed_;
    std::vector<bool> is_prescribed_;
    std::vector<dealii::Point<dim>> support_points_;
    std::vector<unsigned int> dof_component_; // displacement component of each dof
    dealii::Vector<double> body_force_, nodal_force_;
    struct RampedLoad {
        dealii::Vector<double> force;
        double ramp_time;
    };
    std::vector<RampedLoad> loads_;
    State state_;
    int last_iterations_ = 0;
    double alpha_m_ = 0.0, alpha_f_ = 0.0, beta_ = 0.25, gamma_ = 0.5;
};

} // namespace fsi::fem
