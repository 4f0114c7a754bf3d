#include "fsi/fem/fem_adapter.hpp"

#include "fsi/core/error.hpp"
#include "fsi/coupling/coupled_run.hpp"
#include "fsi/fem/interface_band.hpp"

#include <sstream>

namespace fsi::fem {

FemSolidAdapter::FemSolidAdapter(const FemSettings& settings,
                                 const std::filesystem::path& output_dir)
    : settings_(settings), model_(settings_), probes_(model_, settings_.probes),
      snapshots_(output_dir, "solid"), probe_writer_(output_dir / "probes.csv", probes_.columns()) {
}

void FemSolidAdapter::initialize(const coupling::Welcome& welcome) {
    requirements_ = welcome.ghost_requirements;
    if (!requirements_.stated()) {
        throw coupling::CouplingError(
            "fem_solid: the Welcome states no ghost requirements (spacing and band depth of "
            "the fluid): cannot place the interface points");
    }
    ElasticModel::State start = model_.state();
    start.time = welcome.t_begin;
    model_.restore(start);
    if (settings_.analysis == Analysis::dynamic) {
        model_.initialize_dynamics();
    }
}

coupling::InterfaceDescription FemSolidAdapter::describe() {
    std::vector<BoxSettings> boxes;
    for (const BodySettings& body : settings_.bodies) {
        boxes.push_back(body.box);
    }
    BandPoints band =
        band_points(boxes, settings_.coupling.wetted, requirements_.spacing,
                    requirements_.band_depth, requirements_.lattice_origin, settings_.element_size);
    if (band.positions.empty()) {
        throw core::ConfigError("fem_solid: no interface point: the body (inside [solid.coupling] "
                                "wetted_lower/upper, if given) has no part within the band depth");
    }
    if (settings_.coupling.cell_transfer) {
        // Each point stands for its cell ∩ band: at its centroid, with cell averages.
        band.positions = band.centroids;
        sampler_ = std::make_unique<PointSampler>(model_, band.quadrature);
    } else {
        sampler_ = std::make_unique<PointSampler>(model_, band.positions);
    }
    coupling::InterfaceDescription description;
    for (std::size_t s = 0; s < band.positions.size(); ++s) {
        description.ids.push_back(static_cast<core::ParticleId>(s));
    }
    description.reference_positions = band.positions;
    reference_ = band.positions;
    description.volumes = band.volumes;
    forces_.assign(band.positions.size(), Vec::Zero());
    nodal_force_.reinit(model_.dof_count());
    std::ostringstream s;
    double area = 0.0;
    for (double v : band.volumes) {
        area += v;
    }
    s << band.positions.size() << " interface points on the fluid lattice (spacing "
      << requirements_.spacing << " m, band depth " << requirements_.band_depth << " m), band area "
      << area << " m^2";
    core::log_info("solid", s.str());
    return description;
}

void FemSolidAdapter::write_interface(coupling::InterfaceData& data) {
    const std::size_t n = sampler_->size();
    data.positions.resize(n);
    data.velocities.resize(n);
    data.accelerations.resize(n);
    sampler_->evaluate(model_.displacement(), values_);
    for (std::size_t s = 0; s < n; ++s) {
        data.positions[s] = reference_[s] + values_[s];
    }
    sampler_->evaluate(model_.velocity(), data.velocities);
    sampler_->evaluate(model_.acceleration(), data.accelerations);
}

void FemSolidAdapter::read_interface(const coupling::InterfaceData& data, double, double) {
    nodal_force_ = 0.0;
    sampler_->distribute(data.forces, nodal_force_);
    model_.set_nodal_force(nodal_force_);
    if (settings_.analysis == Analysis::dynamic) {
        // The window's force is constant over the window and jumps at its start: restart the
        // acceleration from the balance under it (trapezoidal rule of a piecewise-constant load).
        model_.initialize_dynamics();
    }
}

double FemSolidAdapter::stable_time_step() {
    // An implicit step is stable at any size; 0 (or static) asks for one step per window.
    if (settings_.analysis == Analysis::dynamic && settings_.time_step > 0.0) {
        return settings_.time_step;
    }
    return 1e30;
}

void FemSolidAdapter::advance(double t, double dt) {
    if (settings_.analysis == Analysis::dynamic) {
        model_.step(dt);
        return;
    }
    // Static: the equilibrium under this window's loads; the velocity of the interface is
    // the mean one over the step (no inertia, zero acceleration).
    ElasticModel::State before = model_.state();
    model_.solve_static(1.0, t + dt);
    ElasticModel::State after = model_.state();
    after.velocity = after.displacement;
    after.velocity -= before.displacement;
    after.velocity /= dt;
    after.acceleration = 0.0;
    model_.restore(after);
}

void FemSolidAdapter::write_output(double t) {
    if (t == last_output_) {
        return;
    }
    snapshots_.write(model_);
    last_output_ = t;
}

void FemSolidAdapter::write_probes(double t) {
    probes_.sample(model_, probe_values_);
    probe_writer_.write(t, probe_values_);
}

void FemSolidAdapter::finish(double t) {
    write_output(t);
}

void run_coupled_fem(const core::RunOptions& options) {
    const FemCase fem_case = load_fem_case(options, true);
    core::prepare_output_directory(options.output_dir, options.force);
    core::write_text_file(options.output_dir / "config.resolved.toml",
                          fem_case.config.resolved_toml());
    FemSolidAdapter adapter(fem_case.settings, options.output_dir);
    {
        std::ostringstream s;
        s << "case " << fem_case.header.name << ": " << adapter.model().mesh().n_active_cells()
          << " Q" << fem_case.settings.degree << " cells, " << adapter.model().dof_count()
          << " dofs";
        core::log_info("solid", s.str());
    }
    coupling::CoupledRunOptions coupled;
    coupled.endpoint = options.coupler_endpoint;
    coupled.keys_dir = options.keys_dir;
    coupled.role = coupling::Role::solid;
    coupled.solver_name = "fem_solid";
    coupled.quiet = options.quiet;
    coupling::run_coupled(adapter, coupled);
}

} // namespace fsi::fem
