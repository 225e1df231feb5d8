// A model folder's network files (dbn.npz, denoiser.npz) on arbitrary archives: the .npz reader,
// the format stamp, the stored config (checked, and bounded against the weights the file holds,
// before the network is built), the weights and the training data's description. Model folders
// are shared like datasets, so these files are untrusted input.
//
// A byte mutated inside a stored member breaks the member's CRC-32, so plain mutation would
// never get past the zip layer (fuzz_npz fuzzes that layer). This harness's mutator changes one
// member (its bytes, its name, or its presence) and zips the members again with valid checksums.
#include <zip.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "generate/model_files.h"

namespace {

struct Member {
  std::string name;
  std::string bytes;
};

struct ZipClose {
  void operator()(zip_t* zip) const { zip_discard(zip); }
};

// Every member of the zip at `path`, or nothing when libzip cannot read it all.
std::optional<std::vector<Member>> read_members(const std::string& path) {
  int error = 0;
  std::unique_ptr<zip_t, ZipClose> zip(zip_open(path.c_str(), ZIP_RDONLY, &error));
  if (!zip) return std::nullopt;
  std::vector<Member> members;
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t stat;
    if (zip_stat_index(zip.get(), i, 0, &stat) != 0 || stat.size > (size_t{1} << 24)) return std::nullopt;
    zip_file_t* file = zip_fopen_index(zip.get(), i, 0);
    if (!file) return std::nullopt;
    Member m{stat.name, std::string(stat.size, '\0')};
    const zip_int64_t got = zip_fread(file, m.bytes.data(), stat.size);
    zip_fclose(file);
    if (got != static_cast<zip_int64_t>(stat.size)) return std::nullopt;
    members.push_back(std::move(m));
  }
  return members;
}

// The members as a zip of stored members at `path`, as np.savez writes them.
bool write_members(const std::vector<Member>& members, const std::string& path) {
  int error = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!zip) return false;
  for (const Member& m : members) {
    zip_source_t* source = zip_source_buffer(zip, m.bytes.data(), m.bytes.size(), 0);
    const zip_int64_t index = source ? zip_file_add(zip, m.name.c_str(), source, ZIP_FL_OVERWRITE) : -1;
    if (index < 0) {
      if (source) zip_source_free(source);
      continue;  // an empty or duplicate name: that member is dropped
    }
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0);
  }
  return zip_close(zip) == 0;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  const std::string in = troupe::fuzz::input_file(data, size, ".mutating.npz");
  auto members = read_members(in);
  if (!members || members->empty()) return LLVMFuzzerMutate(data, size, max_size);
  std::minstd_rand random(seed);
  const size_t chosen = random() % members->size();
  Member& member = (*members)[chosen];
  switch (random() % 16) {
    case 0:  // a member missing
      members->erase(members->begin() + static_cast<std::ptrdiff_t>(chosen));
      break;
    case 1:
    case 2: {  // another name
      const size_t old_size = member.name.size();
      member.name.resize(old_size + 16);
      member.name.resize(LLVMFuzzerMutate(reinterpret_cast<uint8_t*>(member.name.data()), old_size, member.name.size()));
      break;
    }
    default: {  // other bytes: the .npy header or the values
      const size_t old_size = member.bytes.size();
      member.bytes.resize(old_size + 64);
      member.bytes.resize(
          LLVMFuzzerMutate(reinterpret_cast<uint8_t*>(member.bytes.data()), old_size, member.bytes.size()));
    }
  }
  const std::string out = in + ".out";
  if (!write_members(*members, out)) return LLVMFuzzerMutate(data, size, max_size);
  const std::string zipped = read_file(out);
  if (zipped.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, zipped.data(), zipped.size());
  return zipped.size();
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = troupe::fuzz::input_file(data, size, ".npz");
  // Both readers on every input: which network a file holds is only known from its stamp.
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::generate::load_dbn_file(path, 2); });
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::generate::load_denoiser_file(path, 2); });
  return 0;
}
