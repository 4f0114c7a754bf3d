#include "fsi/adapters/solid_adapter.hpp"

#include "fsi/adapters/participant_checkpoint.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/coupling/coupled_run.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fsi::adapters {

using core::Vec;

namespace {

core::Box bounding_box(std::span<const Vec> points, double margin) {
    core::Box box;
    box.lower = Vec::Constant(std::numeric_limits<double>::max());
    box.upper = Vec::Constant(std::numeric_limits<double>::lowest());
    for (const Vec& x : points) {
        box.lower = box.lower.cwiseMin(x);
        box.upper = box.upper.cwiseMax(x);
    }
    box.lower.array() -= margin;
    box.upper.array() += margin;
    return box;
}

} // namespace

SolidCouplingSettings read_solid_coupling_settings(const core::ConfigTable& solid) {
    SolidCouplingSettings settings;
    const auto table = solid.optional_table("coupling");
    if (table && table->has("band_width")) {
        settings.band_width = table->number("band_width", core::positive("m"));
    }
    if (table && (table->has("wetted_lower") || table->has("wetted_upper"))) {
        core::Box box;
        box.lower = table->vector("wetted_lower");
        box.upper = table->vector("wetted_upper");
        if ((box.upper - box.lower).minCoeff() <= 0.0) {
            table->fail("wetted_upper", "must exceed wetted_lower in every component");
        }
        settings.wetted_region = box;
    }
    if (table && (table->has("contact_lower") || table->has("contact_upper"))) {
        core::Box box;
        box.lower = table->vector("contact_lower");
        box.upper = table->vector("contact_upper");
        if ((box.upper - box.lower).minCoeff() <= 0.0) {
            table->fail("contact_upper", "must exceed contact_lower in every component");
        }
        settings.contact_box = box;
    }
    if (table && table->has("band")) {
        settings.whole_body = table->choice("band", {"surface", "all"}) == "all";
    }
    return settings;
}

Index apply_box_contact(std::span<const Vec> reference_positions, const core::Box& box,
                        solid::SolidModel::State& state) {
    Index moved = 0;
    for (std::size_t i = 0; i < reference_positions.size(); ++i) {
        const Vec& X = reference_positions[i];
        if (!box.contains(X)) {
            continue;
        }
        bool hit = false;
        for (int d = 0; d < core::kDim; ++d) {
            const double x = X(d) + state.displacement[i](d);
            if (x < box.lower(d)) {
                state.displacement[i](d) = box.lower(d) - X(d);
                state.velocity[i](d) = std::max(state.velocity[i](d), 0.0);
                hit = true;
            } else if (x > box.upper(d)) {
                state.displacement[i](d) = box.upper(d) - X(d);
                state.velocity[i](d) = std::min(state.velocity[i](d), 0.0);
                hit = true;
            }
        }
        moved += hit ? 1 : 0;
    }
    return moved;
}

std::vector<Index> select_band(const solid::SolidModel& model,
                               const SolidCouplingSettings& settings) {
    const bool whole_body = settings.whole_body.value_or(model.parameters().critical_stretch > 0.0);
    if (!whole_body) {
        return interface_band(model.reference_positions(), model.dx(), settings.band_width,
                              settings.wetted_region);
    }
    std::vector<Index> band;
    for (Index i = 0; i < model.size(); ++i) {
        if (!settings.wetted_region ||
            settings.wetted_region->contains(model.reference_positions()[i])) {
            band.push_back(i);
        }
    }
    return band;
}

std::vector<Index> surface_particles(std::span<const Vec> reference_positions, double dx) {
    if (reference_positions.empty()) {
        return {};
    }
    const double radius = 1.01 * dx;
    core::CellList cells(bounding_box(reference_positions, 2.0 * radius), radius);
    cells.build(reference_positions);
    core::NeighbourList neighbours;
    cells.query(reference_positions, radius, true, neighbours);
    std::vector<Index> surface;
    for (Index i = 0; i < static_cast<Index>(reference_positions.size()); ++i) {
        if (neighbours.count(i) < 2 * core::kDim) {
            surface.push_back(i);
        }
    }
    return surface;
}

std::vector<Index> interface_band(std::span<const Vec> reference_positions, double dx,
                                  double band_width,
                                  const std::optional<core::Box>& wetted_region) {
    const std::vector<Index> surface = surface_particles(reference_positions, dx);
    if (surface.empty()) {
        return {};
    }
    std::vector<Vec> surface_points;
    surface_points.reserve(surface.size());
    for (Index i : surface) {
        surface_points.push_back(reference_positions[i]);
    }
    // Inclusive up to round-off: lattice particles exactly band_width deep belong to the band.
    const double radius = band_width * (1.0 + 1e-9);
    core::CellList cells(bounding_box(reference_positions, 2.0 * radius), radius);
    cells.build(surface_points);
    core::NeighbourList near;
    cells.query(reference_positions, radius, false, near);
    std::vector<Index> band;
    for (Index i = 0; i < static_cast<Index>(reference_positions.size()); ++i) {
        if (near.count(i) == 0) {
            continue;
        }
        if (wetted_region && !wetted_region->contains(reference_positions[i])) {
            continue;
        }
        band.push_back(i);
    }
    return band;
}

SolidAdapter::SolidAdapter(solid::SolidCase solid_case, std::vector<Index> band,
                           std::filesystem::path output_dir)
    : case_(std::move(solid_case)), band_(std::move(band)), output_dir_(std::move(output_dir)) {
    forces_.assign(band_.size(), Vec::Zero());
    pressures_.assign(band_.size(), 0.0);
}

SolidAdapter::SolidAdapter(solid::SolidCase solid_case, SolidCouplingSettings settings,
                           std::filesystem::path output_dir)
    : case_(std::move(solid_case)), output_dir_(std::move(output_dir)),
      settings_(std::move(settings)) {}

void SolidAdapter::select_band_for(const coupling::GhostRequirements& needs) {
    const solid::SolidModel& model = *case_.model;
    if (!(settings_->band_width > 0.0)) {
        if (!needs.stated()) {
            throw core::ConfigError("solid: the fluid stated no band depth (ghost requirements) "
                                    "and solid.coupling.band_width is not given");
        }
        settings_->band_width = needs.band_depth;
    }
    band_ = select_band(model, *settings_);
    if (band_.empty()) {
        throw core::ConfigError("solid: the interface band is empty: no solid particle lies on "
                                "a free surface inside the wetted region "
                                "(solid.coupling.wetted_lower / wetted_upper)");
    }
    forces_.assign(band_.size(), Vec::Zero());
    pressures_.assign(band_.size(), 0.0);
    std::ostringstream s;
    s << model.size() << " particles, " << band_.size() << " in the interface band (width "
      << settings_->band_width << " m"
      << (needs.stated() ? ", the fluid asked for " + std::to_string(needs.band_depth) + " m" : "")
      << ")";
    core::log_info("solid", s.str());
}

SolidAdapter::~SolidAdapter() = default;

coupling::InterfaceDescription SolidAdapter::describe() {
    coupling::InterfaceDescription description;
    const solid::SolidModel& model = *case_.model;
    description.ids.reserve(band_.size());
    for (Index i : band_) {
        description.ids.push_back(static_cast<core::ParticleId>(i));
        description.reference_positions.push_back(model.reference_positions()[i]);
        description.volumes.push_back(model.volumes()[i]);
    }
    return description;
}

void SolidAdapter::initialize(const coupling::Welcome& welcome) {
    check_restart_flags("solid", restart_, welcome.restart_window);
    if (settings_) {
        select_band_for(welcome.ghost_requirements);
    }
    if (!output_dir_.empty()) {
        probe_columns_ = solid::probe_columns(case_.probes);
        for (int d = 0; d < core::kDim; ++d) {
            probe_columns_.push_back(std::string("fluid_load.f") + "xyz"[d]);
        }
        if (!restart_) { // a restart continues the files in read_checkpoint
            snapshots_ = std::make_unique<core::SnapshotWriter>(output_dir_, "solid");
            probe_writer_ =
                std::make_unique<core::ProbeWriter>(output_dir_ / "probes.csv", probe_columns_);
        }
        snapshot_ = std::make_unique<solid::SolidSnapshot>(*case_.model, band_);
        probe_values_.reserve(probe_columns_.size());
    }
}

void SolidAdapter::write_interface(coupling::InterfaceData& data) {
    const std::size_t n = band_.size();
    data.positions.resize(n);
    data.velocities.resize(n);
    data.accelerations.resize(n);
    case_.model->gather_positions(band_, data.positions);
    case_.model->gather_velocities(band_, data.velocities);
    case_.model->gather_accelerations(band_, data.accelerations);
}

void SolidAdapter::read_interface(const coupling::InterfaceData& data, double /*t_begin*/,
                                  double /*dt_window*/) {
    if (data.forces.size() != band_.size()) {
        throw coupling::CouplingError("solid: received " + std::to_string(data.forces.size()) +
                                      " interface forces for " + std::to_string(band_.size()) +
                                      " interface particles");
    }
    std::copy(data.forces.begin(), data.forces.end(), forces_.begin());
    if (data.pressures.size() == band_.size()) {
        std::copy(data.pressures.begin(), data.pressures.end(), pressures_.begin());
    }
    case_.model->set_external_forces(band_, forces_);
}

void SolidAdapter::advance(double /*t*/, double dt) {
    try {
        case_.model->step(dt);
        if (contact_box_) {
            // Only when some particle is beyond a face: copy the state, correct, restore.
            const solid::SolidModel& model = *case_.model;
            bool outside = false;
            for (Index i = 0; i < model.size() && !outside; ++i) {
                const Vec& X = model.reference_positions()[i];
                const Vec x = X + model.displacements()[i];
                outside = contact_box_->contains(X) && !contact_box_->contains(x);
            }
            if (outside) {
                contact_state_ = model.checkpoint();
                contact_events_ +=
                    apply_box_contact(model.reference_positions(), *contact_box_, contact_state_);
                case_.model->restore(contact_state_);
            }
        }
    } catch (const core::SimulationError&) {
        if (snapshots_) {
            snapshot_->write(*snapshots_, *case_.model, forces_, pressures_);
        }
        throw;
    }
}

void SolidAdapter::write_output(double /*t*/) {
    if (snapshots_) {
        snapshot_->write(*snapshots_, *case_.model, forces_, pressures_);
    }
}

void SolidAdapter::write_probes(double /*t*/) {
    if (!probe_writer_) {
        return;
    }
    solid::sample_probes(case_.probes, *case_.model, probe_values_);
    Vec total = Vec::Zero();
    for (const Vec& f : forces_) {
        total += f;
    }
    for (int d = 0; d < core::kDim; ++d) {
        probe_values_.push_back(total[d]);
    }
    probe_writer_->write(case_.model->time(), probe_values_);
}

void SolidAdapter::finish(double /*t*/) {
    std::ostringstream s;
    s << "solid coupled run finished: t = " << case_.model->time() << " s, "
      << case_.model->step_count() << " steps, " << case_.model->size() << " particles, "
      << band_.size() << " interface particles";
    if (contact_box_) {
        s << ", " << contact_events_ << " contact corrections";
    }
    core::log_info("solid", s.str());
}

void SolidAdapter::checkpoint() {
    saved_ = case_.model->checkpoint();
}

void SolidAdapter::restore() {
    case_.model->restore(saved_);
}

void SolidAdapter::enable_checkpoints(std::string resolved_config, bool restart) {
    resolved_config_ = std::move(resolved_config);
    restart_ = restart;
}

std::string SolidAdapter::write_checkpoint(const coupling::LoopState& loop) {
    const auto started = std::chrono::steady_clock::now();
    const std::filesystem::path file = checkpoint_file(output_dir_, loop.window);
    std::filesystem::create_directories(file.parent_path());
    core::CheckpointWriter writer(file);
    writer("config", resolved_config_);
    coupling::LoopState state = loop;
    archive_loop(writer, state);
    writer("adapter.band", band_);
    case_.model->write_state(writer);
    writer("adapter.forces", forces_);
    writer("adapter.pressures", pressures_);
    writer("adapter.contact_events", contact_events_);
    write_output_sizes(writer, *snapshots_, *probe_writer_);
    writer.commit();
    log_checkpoint("solid", file, started, case_.model->size());
    return file.string();
}

void SolidAdapter::keep_checkpoint(std::int64_t window) {
    keep_only_checkpoint(output_dir_, window);
}

coupling::LoopState SolidAdapter::read_checkpoint(std::int64_t window) {
    const std::filesystem::path file = checkpoint_file(output_dir_, window);
    core::CheckpointReader reader(file);
    coupling::LoopState loop;
    check_checkpoint(reader, resolved_config_, window, loop);
    std::vector<Index> band;
    reader("adapter.band", band);
    if (band != band_) {
        throw core::ConfigError("checkpoint '" + file.string() +
                                "': another interface band (a checkpoint of another case)");
    }
    case_.model->read_state(reader);
    std::vector<Vec> forces;
    std::vector<double> pressures;
    reader("adapter.forces", forces);
    reader("adapter.pressures", pressures);
    reader("adapter.contact_events", contact_events_);
    if (forces.size() != band_.size() || pressures.size() != band_.size()) {
        throw core::ConfigError("checkpoint '" + file.string() +
                                "': interface arrays of another size (damaged file?)");
    }
    forces_ = std::move(forces);
    pressures_ = std::move(pressures);
    // Everything read: only now are the outputs cut back to the checkpoint.
    reopen_outputs(reader, output_dir_, "solid", probe_columns_, window, file, snapshots_,
                   probe_writer_);
    return loop;
}

int run_coupled_solid(const core::RunOptions& options) {
    const core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    const core::ConfigTable root = config.root();
    const std::string name = core::read_case_header(root).name;
    solid::SolidCase solid_case = solid::build_solid_case(root.table("solid"));
    SolidCouplingSettings settings = read_solid_coupling_settings(root.table("solid"));
    config.check_all_keys_used({"fluid", "coupling"});
    if (options.restart.empty()) { // a restart continues the output directory as it is
        core::prepare_output_directory(options.output_dir, options.force);
        core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());
    }
    {
        std::ostringstream s;
        s << "case " << name << ": " << solid_case.model->size()
          << " particles, dt = " << solid_case.time_step
          << " s (dt_crit = " << solid_case.critical_time_step << " s)";
        core::log_info("solid", s.str());
    }

    // The band is selected in initialize(), by the band depth the fluid asks for (Welcome).
    SolidAdapter adapter(std::move(solid_case), settings, options.output_dir);
    adapter.enable_checkpoints(config.resolved_toml(), !options.restart.empty());
    if (settings.contact_box) {
        adapter.set_contact_box(*settings.contact_box);
    }
    coupling::CoupledRunOptions coupled;
    coupled.endpoint = options.coupler_endpoint;
    coupled.keys_dir = options.keys_dir;
    coupled.role = coupling::Role::solid;
    coupled.solver_name = "solid_solver";
    coupled.quiet = options.quiet;
    coupling::run_coupled(adapter, coupled);
    return 0;
}

} // namespace fsi::adapters
