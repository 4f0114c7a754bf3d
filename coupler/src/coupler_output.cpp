// The coupler's outputs: windows.csv and the --record file of the solid's exchange
// (coupler_impl.hpp).

#include "coupler_impl.hpp"

#include <cstdint>
#include <iomanip>

namespace fsi::coupler {

// --record FILE: every message to and from the solid but Heartbeats, as the conformance
// kit replays them (conformance/README.md, "Record format": "FSIREC1\n", then per message
// direction 'S' (to the solid) / 'R' (from it), int64 window, uint32 length, the bytes).
void Coupler::Impl::record_message(const Peer& peer_of, char direction, const Envelope& envelope,
                                   const std::string& bytes) {
    if (!recording.is_open() || &peer_of != &peer(Role::solid) ||
        std::holds_alternative<coupling::Heartbeat>(envelope.body)) {
        return;
    }
    const std::int64_t window_index = envelope.window;
    const auto length = static_cast<std::uint32_t>(bytes.size());
    recording.put(direction);
    recording.write(reinterpret_cast<const char*>(&window_index), sizeof(window_index));
    recording.write(reinterpret_cast<const char*>(&length), sizeof(length));
    recording.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    recording.flush();
    if (!recording) {
        throw core::Error("coupler: cannot write the recording " + options.record_file.string() +
                          " (disk full?)");
    }
}

void Coupler::Impl::open_recording() {
    if (options.record_file.empty()) {
        return;
    }
    recording.open(options.record_file, std::ios::binary | std::ios::trunc);
    recording << "FSIREC1\n";
    if (!recording) {
        throw core::Error("coupler: cannot write the recording " + options.record_file.string());
    }
}

void Coupler::Impl::open_windows_csv() {
    if (options.output_dir.empty()) {
        return;
    }
    const auto file = options.output_dir / "windows.csv";
    windows_csv.open(file);
    if (!windows_csv) {
        throw core::Error("coupler: cannot write " + file.string());
    }
    windows_csv << "window,t_begin,t_end,fluid_substeps,solid_substeps,fluid_wall_s,"
                   "solid_wall_s";
    for (int d = 0; d < core::kDim; ++d) {
        windows_csv << ",force_sum_"
                    << "xyz"[d];
    }
    // window_wall_s: the coupler's wall time from the first request of the window to the
    // last answer (compute of both participants + communication + waiting). Then the
    // interface energy up to the window end (coupling/include/fsi/coupling/
    // interface_energy.hpp): work on the solid, of the fluid, created, and
    // max(work on the solid, created) / the fluid's available energy.
    // Then the interface residual (interface_residual.hpp): |r_n|, |x_n - x_{n-1}|,
    // cos(r_n, r_{n-1}) and the amplification factor (NaN while the residual has not
    // alternated for coupling.residual_windows consecutive windows).
    windows_csv << ",window_wall_s,work_solid,work_fluid,energy_created,energy_ratio,"
                   "residual,residual_step,residual_cosine,residual_amplification\n"
                << std::setprecision(17);
}

void Coupler::Impl::log_window(std::int64_t n, const Advanced& fluid, const Advanced& solid,
                               double window_wall_seconds) {
    if (!windows_csv.is_open()) {
        return;
    }
    core::Vec sum = core::Vec::Zero();
    for (const core::Vec& f : fluid.data.forces) { // fixed order: deterministic
        sum += f;
    }
    windows_csv << n << "," << schedule.begin(n) << "," << schedule.end(n) << "," << fluid.substeps
                << "," << solid.substeps << "," << fluid.wall_seconds << "," << solid.wall_seconds;
    for (int d = 0; d < core::kDim; ++d) {
        windows_csv << "," << sum[d];
    }
    windows_csv << "," << window_wall_seconds << "," << energy.solid_work() << ","
                << energy.fluid_work() << "," << energy.created() << "," << energy_ratio() << ","
                << residual.residual() << "," << residual.step() << "," << residual.cosine() << ","
                << residual.amplification() << "\n";
    windows_csv.flush();
}

// Restart: windows.csv continues after the rows of the restored windows.
void Coupler::Impl::continue_windows_csv() {
    if (options.output_dir.empty()) {
        return;
    }
    const auto file = options.output_dir / "windows.csv";
    core::truncate_output_file(file, restored_windows_csv_bytes);
    windows_csv.open(file, std::ios::binary | std::ios::app);
    if (!windows_csv) {
        throw core::Error("coupler: cannot append to " + file.string());
    }
    windows_csv << std::setprecision(17);
}

} // namespace fsi::coupler
