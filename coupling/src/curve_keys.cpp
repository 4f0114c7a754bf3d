#include "fsi/coupling/curve_keys.hpp"

#include "fsi/coupling/messages.hpp"

#include <zmq.h>

#include <fstream>
#include <sys/stat.h>

namespace fsi::coupling {
namespace {

constexpr std::size_t kZ85KeyLength = 40;

std::filesystem::path key_file(const std::filesystem::path& directory, std::string_view name,
                               bool secret) {
    return directory / (std::string(name) + (secret ? ".secret" : ".public"));
}

bool is_z85_key(const std::string& text) {
    if (text.size() != kZ85KeyLength) {
        return false;
    }
    unsigned char decoded[32];
    return zmq_z85_decode(decoded, text.c_str()) != nullptr;
}

} // namespace

bool curve_available() {
    return zmq_has("curve") != 0;
}

CurveKeyPair generate_curve_key_pair() {
    if (!curve_available()) {
        throw CouplingError("this libzmq was built without CURVE: keys cannot be made");
    }
    char public_key[kZ85KeyLength + 1];
    char secret_key[kZ85KeyLength + 1];
    if (zmq_curve_keypair(public_key, secret_key) != 0) {
        throw CouplingError(std::string("cannot make a CURVE key pair: ") +
                            zmq_strerror(zmq_errno()));
    }
    return {public_key, secret_key};
}

void write_curve_key_pair(const std::filesystem::path& directory, std::string_view name,
                          const CurveKeyPair& pair, bool force) {
    std::error_code error;
    std::filesystem::create_directories(directory, error);
    if (error) {
        throw CouplingError("cannot create the key directory '" + directory.string() +
                            "': " + error.message());
    }
    for (const bool secret : {false, true}) {
        const std::filesystem::path file = key_file(directory, name, secret);
        if (!force && std::filesystem::exists(file)) {
            throw CouplingError("'" + file.string() +
                                "' exists: keys are never overwritten (remove them first, or "
                                "choose another directory)");
        }
        const std::filesystem::path temporary = file.string() + ".tmp";
        {
            std::ofstream out(temporary, std::ios::trunc);
            if (secret) {
                // 0600 before the key is in it: no moment at which others can read it.
                ::chmod(temporary.c_str(), S_IRUSR | S_IWUSR);
            }
            out << (secret ? pair.secret_key : pair.public_key) << '\n';
            if (!out) {
                throw CouplingError("cannot write '" + temporary.string() + "'");
            }
        }
        std::filesystem::rename(temporary, file, error);
        if (error) {
            throw CouplingError("cannot write '" + file.string() + "': " + error.message());
        }
    }
}

std::string read_curve_key(const std::filesystem::path& directory, std::string_view name,
                           bool secret) {
    const std::filesystem::path file = key_file(directory, name, secret);
    std::ifstream in(file);
    if (!in) {
        throw CouplingError("cannot read the CURVE key '" + file.string() +
                            "' (make keys with ./fsi keys DIR; each host needs its own .secret "
                            "and the .public keys it checks)");
    }
    if (secret) {
        struct stat info {};
        if (::stat(file.c_str(), &info) == 0 && (info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
            throw CouplingError("the secret key '" + file.string() +
                                "' can be read by others: chmod 600 it");
        }
    }
    std::string text;
    std::getline(in, text);
    if (!is_z85_key(text)) {
        throw CouplingError("'" + file.string() +
                            "' is not a CURVE key (expected 40 Z85 "
                            "characters on the first line)");
    }
    return text;
}

bool is_network_endpoint(std::string_view endpoint) {
    return endpoint.rfind("tcp://", 0) == 0;
}

} // namespace fsi::coupling
