#include "fsi/adapters/fluid_adapter.hpp"

#include "fsi/adapters/participant_checkpoint.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/coupling/coupled_run.hpp"
#include "fsi/coupling/interface_energy.hpp"
#include "fsi/fluid/fluid_run.hpp"

#include <cmath>
#include <sstream>

namespace fsi::adapters {

using core::Vec;

FluidCouplingSettings read_fluid_coupling_settings(const core::ConfigTable& fluid) {
    FluidCouplingSettings settings;
    if (const auto table = fluid.optional_table("coupling")) {
        settings.no_slip = table->choice_or("slip", "no", {"no", "free"}) == "no";
        settings.one_sided = table->boolean_or("one_sided", false);
        settings.solid_guard = table->boolean_or("solid_guard", true);
        const std::string acceleration =
            table->choice_or("ghost_acceleration", "solid", {"solid", "window_mean", "none"});
        settings.acceleration = acceleration == "solid"         ? GhostAcceleration::solid
                                : acceleration == "window_mean" ? GhostAcceleration::window_mean
                                                                : GhostAcceleration::none;
    }
    return settings;
}

FluidAdapter::FluidAdapter(fluid::FluidCase scene, FluidCouplingSettings settings,
                           std::filesystem::path output_dir)
    : scene_(std::move(scene)), settings_(settings), output_dir_(std::move(output_dir)) {}

FluidAdapter::~FluidAdapter() = default;

coupling::GhostRequirements FluidAdapter::ghost_requirements() {
    const fluid::FluidParameters& parameters = scene_.parameters;
    coupling::GhostRequirements needs;
    needs.spacing = parameters.dx;
    needs.band_depth = parameters.support_radius();
    needs.dim = core::kDim;
    needs.lattice_origin = scene_.tank_inner.lower;
    needs.lattice_origin.array() += 0.5 * parameters.dx;
    return needs;
}

double FluidAdapter::available_energy() {
    if (scene_.motion.moving) {
        return 0.0; // the tank's motion supplies energy: no bound known
    }
    const fluid::FluidParameters& parameters = scene_.parameters;
    const double volume = std::pow(parameters.dx, core::kDim);
    std::vector<double> mass(scene_.fluid.position.size(), parameters.rest_density * volume);
    for (std::size_t i = 0; i < scene_.fluid.density.size(); ++i) {
        mass[i] = scene_.fluid.density[i] * volume;
    }
    // The lowest point the water can reach: the tank's floor (its inner box).
    return coupling::available_energy(scene_.fluid.position, scene_.fluid.velocity, mass,
                                      parameters.gravity, scene_.tank_inner);
}

void FluidAdapter::initialize(const coupling::Welcome& welcome) {
    check_restart_flags("fluid", restart_, welcome.restart_window);
    const coupling::InterfaceDescription& band = welcome.solid_interface;
    fluid::FluidParameters& parameters = scene_.parameters;

    // Remove the water the solid occupies: fluid particles closer to a band particle than
    // half the mean spacing of the two lattices.
    if (band.size() > 0) {
        double mean_volume = 0.0;
        for (double v : band.volumes) {
            mean_volume += v;
        }
        mean_volume /= static_cast<double>(band.size());
        const double solid_dx = std::pow(mean_volume, 1.0 / core::kDim);
        const double tolerance = 0.5 * (parameters.dx + solid_dx) * (1.0 - 1e-9);
        for (const Vec& x : band.reference_positions) {
            if (!parameters.domain.contains(x)) {
                std::ostringstream what;
                what << "fluid: the solid interface particle at (" << x.transpose()
                     << ") lies outside the fluid domain; the solid must be inside the tank";
                throw core::ConfigError(what.str());
            }
        }
        core::Box box = parameters.domain;
        box.lower.array() -= tolerance;
        box.upper.array() += tolerance;
        core::CellList cells(box, tolerance);
        cells.build(band.reference_positions);
        core::NeighbourList overlaps;
        cells.query(scene_.fluid.position, tolerance, false, overlaps);
        fluid::FluidInit kept;
        const bool has_velocity = !scene_.fluid.velocity.empty();
        const bool has_density = !scene_.fluid.density.empty();
        for (std::size_t i = 0; i < scene_.fluid.position.size(); ++i) {
            if (overlaps.count(static_cast<Index>(i)) > 0) {
                ++removed_;
                continue;
            }
            kept.position.push_back(scene_.fluid.position[i]);
            if (has_velocity) {
                kept.velocity.push_back(scene_.fluid.velocity[i]);
            }
            if (has_density) {
                kept.density.push_back(scene_.fluid.density[i]);
            }
        }
        scene_.fluid = std::move(kept);
        // Where the solid is buried in a wall (a clamped root), it replaces the wall's ghosts.
        cells.query(scene_.walls.position, tolerance, false, overlaps);
        fluid::WallInit walls;
        walls.moving = scene_.walls.moving;
        for (std::size_t s = 0; s < scene_.walls.position.size(); ++s) {
            if (overlaps.count(static_cast<Index>(s)) > 0) {
                ++removed_walls_;
                continue;
            }
            walls.position.push_back(scene_.walls.position[s]);
            if (!scene_.walls.no_slip.empty()) {
                walls.no_slip.push_back(scene_.walls.no_slip[s]);
            }
        }
        scene_.walls = std::move(walls);
    }

    parameters.one_sided_external = settings_.one_sided;
    parameters.guard_solid = settings_.solid_guard;
    solver_ =
        std::make_unique<fluid::FluidModel>(parameters, scene_.fluid, scene_.walls, scene_.motion);
    solver_->add_external_ghosts(band.reference_positions, band.volumes, settings_.no_slip);
    const std::vector<Vec> zero(band.size(), Vec::Zero());
    solver_->set_external_state(welcome.t_begin, band.reference_positions, zero, zero);
    acceleration_.assign(band.size(), Vec::Zero());
    last_velocity_.assign(band.size(), Vec::Zero());
    solver_->evaluate_rates(); // ghost pressures and reactions of the initial state
    last_dt_ =
        scene_.fixed_time_step > 0.0 ? scene_.fixed_time_step : solver_->stable_time_step().value();

    if (!output_dir_.empty()) {
        probes_ = std::make_unique<fluid::FluidProbes>(scene_.probes, scene_.tank_inner,
                                                       scene_.motion, scene_.closed_top);
        probe_columns_ = probes_->columns();
        probe_columns_.push_back("diagnostics.solid_guard_events");
        if (!restart_) { // a restart continues the files in read_checkpoint
            snapshots_ = std::make_unique<core::SnapshotWriter>(output_dir_, "fluid");
            probe_writer_ =
                std::make_unique<core::ProbeWriter>(output_dir_ / "probes.csv", probe_columns_);
        }
        snapshot_ = std::make_unique<fluid::FluidSnapshot>(*solver_);
        probe_values_.reserve(probe_columns_.size());
    }
    std::ostringstream s;
    s << "case " << scene_.name << ": " << solver_->fluid_count() << " fluid particles ("
      << removed_ << " removed inside the solid), " << solver_->wall_count() << " wall ghosts ("
      << removed_walls_ << " replaced by the solid), " << band.size()
      << " solid interface ghosts, dx = " << parameters.dx << " m, c0 = " << parameters.sound_speed
      << " m/s";
    core::log_info("fluid", s.str());
}

void FluidAdapter::write_interface(coupling::InterfaceData& data) {
    const std::span<const Vec> impulses = solver_->external_impulses();
    const std::span<const Vec> reactions = solver_->external_reactions();
    const std::span<const double> pressures = solver_->external_pressures();
    const std::size_t n = impulses.size();
    data.forces.resize(n);
    data.pressures.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        // Window 0 (nothing advanced yet): the force of the initial state.
        data.forces[k] =
            window_duration_ > 0.0 ? Vec(impulses[k] / window_duration_) : reactions[k];
        data.pressures[k] = pressures[k];
    }
}

void FluidAdapter::read_interface(const coupling::InterfaceData& data, double t_begin,
                                  double /*dt_window*/) {
    switch (settings_.acceleration) {
    case GhostAcceleration::solid:
        solver_->set_external_state(t_begin, data.positions, data.velocities, data.accelerations);
        break;
    case GhostAcceleration::window_mean: {
        const double span = t_begin - last_window_start_;
        for (std::size_t k = 0; k < acceleration_.size(); ++k) {
            acceleration_[k] = have_last_velocity_ && span > 0.0
                                   ? Vec((data.velocities[k] - last_velocity_[k]) / span)
                                   : Vec::Zero();
            last_velocity_[k] = data.velocities[k];
        }
        have_last_velocity_ = true;
        last_window_start_ = t_begin;
        solver_->set_external_state(t_begin, data.positions, data.velocities, acceleration_);
        break;
    }
    case GhostAcceleration::none:
        solver_->set_external_state(t_begin, data.positions, data.velocities, acceleration_);
        break;
    }
    solver_->reset_external_impulses();
    window_duration_ = 0.0;
}

double FluidAdapter::stable_time_step() {
    return scene_.fixed_time_step > 0.0 ? scene_.fixed_time_step
                                        : solver_->stable_time_step().value();
}

void FluidAdapter::advance(double /*t*/, double dt) {
    try {
        solver_->step(dt);
        fluid::log_removed_particles(*solver_);
    } catch (const core::SimulationError&) {
        if (snapshots_) {
            snapshot_->write(*snapshots_, *solver_); // the last good state (restored by step)
        }
        throw;
    }
    window_duration_ += dt;
    last_dt_ = dt;
}

void FluidAdapter::write_output(double /*t*/) {
    if (snapshots_) {
        snapshot_->write(*snapshots_, *solver_);
    }
}

void FluidAdapter::write_probes(double /*t*/) {
    if (probe_writer_) {
        probes_->evaluate(*solver_, last_dt_, probe_values_);
        probe_values_.push_back(static_cast<double>(solver_->solid_guard_events()));
        probe_writer_->write(solver_->time(), probe_values_);
    }
}

void FluidAdapter::finish(double /*t*/) {
    std::ostringstream s;
    s << "fluid coupled run finished: t = " << solver_->time() << " s, " << solver_->step_count()
      << " steps, " << solver_->total_fallbacks() << " shape-tensor fallbacks, "
      << solver_->guard_events() << " wall-guard events, " << solver_->solid_guard_events()
      << " solid-guard events (deepest " << solver_->solid_guard_max_depth() << " m), "
      << solver_->removed_count() << " fluid particles removed through the open top (mass "
      << solver_->removed_mass() << (core::kDim == 2 ? " kg/m)" : " kg)");
    core::log_info("fluid", s.str());
}

void FluidAdapter::enable_checkpoints(std::string resolved_config, bool restart) {
    resolved_config_ = std::move(resolved_config);
    restart_ = restart;
}

template <class Archive> void FluidAdapter::archive_window_state(Archive& a) {
    a("adapter.window_duration", window_duration_);
    a("adapter.last_dt", last_dt_);
    a("adapter.acceleration", acceleration_);
    a("adapter.last_velocity", last_velocity_);
    a("adapter.last_window_start", last_window_start_);
    a("adapter.have_last_velocity", have_last_velocity_);
}

std::string FluidAdapter::write_checkpoint(const coupling::LoopState& loop) {
    const auto started = std::chrono::steady_clock::now();
    const std::filesystem::path file = checkpoint_file(output_dir_, loop.window);
    std::filesystem::create_directories(file.parent_path());
    core::CheckpointWriter writer(file);
    writer("config", resolved_config_);
    coupling::LoopState state = loop;
    archive_loop(writer, state);
    solver_->write_state(writer);
    archive_window_state(writer);
    write_output_sizes(writer, *snapshots_, *probe_writer_);
    writer.commit();
    log_checkpoint("fluid", file, started, solver_->fluid_count() + solver_->ghost_count());
    return file.string();
}

void FluidAdapter::keep_checkpoint(std::int64_t window) {
    keep_only_checkpoint(output_dir_, window);
}

coupling::LoopState FluidAdapter::read_checkpoint(std::int64_t window) {
    const std::filesystem::path file = checkpoint_file(output_dir_, window);
    core::CheckpointReader reader(file);
    coupling::LoopState loop;
    check_checkpoint(reader, resolved_config_, window, loop);
    solver_->read_state(reader);
    archive_window_state(reader);
    // Everything read: only now are the outputs cut back to the checkpoint.
    reopen_outputs(reader, output_dir_, "fluid", probe_columns_, window, file, snapshots_,
                   probe_writer_);
    return loop;
}

int run_coupled_fluid(const core::RunOptions& options) {
    const core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    fluid::FluidCase scene = fluid::build_fluid_case(config);
    const FluidCouplingSettings settings =
        read_fluid_coupling_settings(config.root().table("fluid"));
    config.check_all_keys_used({"solid", "coupling"});
    if (options.restart.empty()) { // a restart continues the output directory as it is
        core::prepare_output_directory(options.output_dir, options.force);
        core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());
    }

    FluidAdapter adapter(std::move(scene), settings, options.output_dir);
    adapter.enable_checkpoints(config.resolved_toml(), !options.restart.empty());
    coupling::CoupledRunOptions coupled;
    coupled.endpoint = options.coupler_endpoint;
    coupled.keys_dir = options.keys_dir;
    coupled.role = coupling::Role::fluid;
    coupled.solver_name = "fluid_solver";
    coupled.quiet = options.quiet;
    coupling::run_coupled(adapter, coupled);
    return 0;
}

} // namespace fsi::adapters
