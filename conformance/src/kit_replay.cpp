// Record files and check 10 (replay): the coupler's side of a recorded exchange played
// against the solid alone, every Advanced compared bit for bit with the recorded one.
//
// Record format (also written by `coupler --record FILE`): the 8 bytes "FSIREC1\n", then per
// message: 1 byte direction ('S' sent to the solid, 'R' received from it), the window as a
// little-endian int64, the length as a little-endian uint32, that many bytes of the serialised
// fsi.v2.Envelope. Heartbeats are not recorded.
#include "fsi/conformance/kit.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace fsi::conformance {
namespace {

constexpr char kMagic[] = "FSIREC1\n";

template <typename T> void put(std::ostream& out, T value) {
    unsigned char bytes[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) {
        bytes[i] =
            static_cast<unsigned char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xff);
    }
    out.write(reinterpret_cast<const char*>(bytes), sizeof(T));
}

template <typename T> bool get(std::istream& in, T& value) {
    unsigned char bytes[sizeof(T)];
    if (!in.read(reinterpret_cast<char*>(bytes), sizeof(T))) {
        return false;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
        v |= static_cast<std::uint64_t>(bytes[i]) << (8 * i);
    }
    value = static_cast<T>(v);
    return true;
}

// First bitwise difference of two Advanced data sets, empty if identical.
std::string first_difference(const coupling::InterfaceData& recorded,
                             const coupling::InterfaceData& replayed,
                             const coupling::InterfaceDescription& points, std::int64_t window) {
    const std::pair<const char*,
                    std::pair<const std::vector<core::Vec>*, const std::vector<core::Vec>*>>
        fields[] = {{"positions", {&recorded.positions, &replayed.positions}},
                    {"velocities", {&recorded.velocities, &replayed.velocities}},
                    {"accelerations", {&recorded.accelerations, &replayed.accelerations}}};
    std::ostringstream what;
    what << std::setprecision(17);
    for (const auto& [field, arrays] : fields) {
        const auto& [a, b] = arrays;
        if (a->size() != b->size()) {
            what << "window " << window << ", " << field << ": " << a->size()
                 << " recorded values, " << b->size() << " replayed";
            return what.str();
        }
        for (std::size_t s = 0; s < a->size(); ++s) {
            for (int d = 0; d < core::kDim; ++d) {
                const double x = (*a)[s][d];
                const double y = (*b)[s][d];
                if (std::bit_cast<std::uint64_t>(x) != std::bit_cast<std::uint64_t>(y)) {
                    what << "window " << window << ", " << field << ", point "
                         << (s < points.ids.size() ? points.ids[s] : -1) << " (index " << s
                         << "), component " << d << ": recorded " << x << ", replayed " << y;
                    return what.str();
                }
            }
        }
    }
    return {};
}

} // namespace

void write_record(const std::filesystem::path& file, const std::vector<RecordEntry>& entries) {
    std::ofstream out(file, std::ios::binary);
    out.write(kMagic, 8);
    for (const RecordEntry& e : entries) {
        out.put(e.direction);
        put<std::int64_t>(out, e.window);
        put<std::uint32_t>(out, static_cast<std::uint32_t>(e.bytes.size()));
        out.write(e.bytes.data(), static_cast<std::streamsize>(e.bytes.size()));
    }
    if (!out) {
        throw CheckFailure("cannot write the record file " + file.string());
    }
}

std::vector<RecordEntry> read_record(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    char magic[8] = {};
    if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) {
        throw CheckFailure(file.string() + " is not a record file (it must begin with FSIREC1)");
    }
    std::vector<RecordEntry> entries;
    char direction = 0;
    while (in.get(direction)) {
        RecordEntry e;
        e.direction = direction;
        std::uint32_t length = 0;
        if ((direction != 'S' && direction != 'R') || !get(in, e.window) || !get(in, length)) {
            throw CheckFailure(file.string() + ": corrupt record " +
                               std::to_string(entries.size() + 1));
        }
        e.bytes.resize(length);
        if (!in.read(e.bytes.data(), length)) {
            throw CheckFailure(file.string() + ": record " + std::to_string(entries.size() + 1) +
                               " is truncated");
        }
        entries.push_back(std::move(e));
    }
    return entries;
}

void Kit::check_replay() {
    const std::string name = "replay";
    std::vector<RecordEntry> entries;
    try {
        entries = read_record(*options_.replay);
    } catch (const CheckFailure& failure) {
        add(Status::fail, name, failure.what());
        return;
    }
    Session session(options_.command, name);
    try {
        coupling::InterfaceDescription points;
        std::size_t compared = 0;
        bool finished = false;
        for (const RecordEntry& e : entries) {
            const coupling::Envelope recorded = coupling::decode(e.bytes, "the record file");
            if (e.direction == 'S') {
                session.send_bytes(e.bytes);
                finished = finished || std::holds_alternative<coupling::Finish>(recorded.body);
                continue;
            }
            const std::string awaited = "its " + std::string(coupling::body_name(recorded.body)) +
                                        " of window " + std::to_string(e.window);
            const coupling::Envelope got = session.receive(60.0, awaited);
            if (got.body.index() != recorded.body.index() || got.window != recorded.window) {
                throw CheckFailure(
                    "the solid sent a " + std::string(coupling::body_name(got.body)) +
                    " of window " + std::to_string(got.window) +
                    ", recorded: " + std::string(coupling::body_name(recorded.body)) +
                    " of window " + std::to_string(recorded.window) + " (obligation 10)");
            }
            if (const auto* def = std::get_if<coupling::InterfaceDefinition>(&recorded.body)) {
                points = def->points;
                const auto& mine = std::get<coupling::InterfaceDefinition>(got.body).points;
                if (mine.ids != points.ids || mine.volumes != points.volumes ||
                    mine.reference_positions != points.reference_positions) {
                    throw CheckFailure("the InterfaceDefinition differs from the recorded one "
                                       "(obligation 10)");
                }
            } else if (const auto* advanced = std::get_if<coupling::Advanced>(&recorded.body)) {
                const std::string difference = first_difference(
                    advanced->data, std::get<coupling::Advanced>(got.body).data, points, e.window);
                if (!difference.empty()) {
                    throw CheckFailure("first difference from the recording: " + difference +
                                       " (obligation 10)");
                }
                ++compared;
            }
        }
        if (finished) {
            const std::optional<int> status = session.wait_exit(10.0);
            if (!status || !exited_cleanly(*status)) {
                throw CheckFailure("after the recorded Finish the solid " +
                                   (status ? describe_status(*status)
                                           : std::string("still ran 10 s later (killed)")));
            }
        }
        add(Status::pass, name,
            std::to_string(entries.size()) + " recorded messages replayed: the " +
                std::to_string(compared) + " Advanced messages are bit-identical (" +
                std::to_string(points.size()) + " points) (obligation 10)");
    } catch (const CheckFailure& failure) {
        add(Status::fail, name, failure.what());
    } catch (const coupling::CouplingError& error) {
        add(Status::fail, name, error.what());
    }
}

} // namespace fsi::conformance
