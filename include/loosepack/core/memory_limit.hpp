#pragma once
// Up-front memory checks: a request that would need more memory than the machine has free
// is refused with a message (exit 2) before it allocates, instead of being killed by the
// kernel mid-run. The estimates are deliberately high (upper bounds from the data
// structures, checked against measured peaks in tests/test_memory_limit.cpp).
#include <optional>
#include <string>

namespace loosepack {

// Largest N accepted anywhere: the neighbour list indexes its pairs (up to about 12 per
// particle) with int, so N stays well below INT_MAX / 16.
inline constexpr long max_particles = 100'000'000;

// Contacts a packing at phi < 1 can have per particle: at most its neighbour-list pairs
// (3D monodisperse within 1.4 d: 11 at phi = 1; 2D bidisperse within 1.8: 4.4).
double max_contacts_per_particle(int dim);

// Peak bytes of relaxing or decompressing n particles with `contacts` contacts: states,
// neighbour and cell lists, minimiser vectors (L-BFGS's 10 pairs the largest), springs
// and the JSON of a checkpoint or state file. Linear in n and in contacts.
double protocol_bytes(int dim, double n, double contacts, bool frictional);

// Peak bytes of the rigidity analysis (SPQR rank, CHOLMOD LDL^T, Lanczos). Not linear: the
// fill-in of the sparse factors grows as n^(4/3) in 3D and n log n in 2D (measured peaks:
// 3D jammed N = 1024, 22 MB; N = 16384, 0.8 GB).
double rigidity_bytes(int dim, double n, bool frictional);

// A decompression of n particles: the protocol at the most contacts, then the rigidity
// analysis of its last state, plus the executable's own footprint.
double decompression_bytes(int dim, double n, bool frictional);

// Bytes of parsing a JSON file of file_bytes (the text and its nlohmann::json tree; about
// 7x measured on state files, 10x assumed).
double json_parse_bytes(double file_bytes);

// Bytes the executable and its libraries occupy before any work (measured 10 MB).
inline constexpr double baseline_bytes = 32.0e6;

// Memory available to a new allocation: MemAvailable of /proc/meminfo, else
// sysconf(_SC_AVPHYS_PAGES) x page size; nullopt when neither can be read.
std::optional<double> available_memory_bytes();

// "1.2 GB", "340 MB", "12 kB".
std::string format_bytes(double bytes);

// Throws InputError "<what> needs about <need> (<how>), but only <available> is available
// (<source>)" when need exceeds the memory available. Does nothing when it cannot be read.
void require_memory(double need_bytes, const std::string& what, const std::string& how);

}  // namespace loosepack
