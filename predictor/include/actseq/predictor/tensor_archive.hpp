// Checks a LibTorch zip archive (weights.pt, checkpoint.pt) before LibTorch reads it: LibTorch trusts the sizes
// a pickle states and reads past a tensor record that is shorter (SIGSEGV or garbage). No LibTorch here, so the
// sanitizer and fuzz builds cover it (fuzz/fuzz_tensor_archive.cpp).
//
// What is checked: the zip's central directory and every record's bytes lie inside the file; every top-level
// `<root>/<name>.pkl` pickle is walked (the opcodes LibTorch's unpickler knows) and each storage it references,
// ('storage', torch.<Type>Storage, key, location, numel), must be a record `<root>/<name>/<key>` holding at least
// numel elements; each tensor rebuilt on a storage (torch._utils._rebuild_tensor_v2) must lie inside it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace actseq::predictor {

// One record of a zip archive: its name and where its (uncompressed or deflated) bytes lie in the file.
struct ZipRecord {
  std::string name;
  std::uint64_t data_offset = 0;
  std::uint64_t stored_size = 0;  // bytes in the file
  std::uint64_t size = 0;         // bytes once extracted
  bool deflated = false;
};

// What the messages call the file a damaged archive is not: "not a weights file or checkpoint (...)".
inline constexpr std::string_view kWeightsOrCheckpoint = "a weights file or checkpoint";
inline constexpr std::string_view kTorchScriptFile = "a TorchScript file";

// The records of a zip archive, in central-directory order. InputError naming `source` and the record when the
// archive is truncated, its directory is damaged, a record lies outside the file, or it uses zip64 or encryption.
std::vector<ZipRecord> read_zip_records(std::string_view bytes, const std::string& source,
                                        std::string_view kind = kWeightsOrCheckpoint);

// Throws InputError naming `source` and the first damaged record or tensor (see the file comment). Also for
// TorchScript files (torch.jit.save's archive: the module's data.pkl and constants.pkl on tensor records, its code
// in deflated records, which are not walked), with kind = kTorchScriptFile.
void check_tensor_archive(std::string_view bytes, const std::string& source,
                          std::string_view kind = kWeightsOrCheckpoint);

}  // namespace actseq::predictor
