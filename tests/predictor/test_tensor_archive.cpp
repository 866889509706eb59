// The record check before LibTorch reads a weights.pt or checkpoint.pt (#24 class 2): a tensor record shorter than
// its tensor, a view past its storage, a missing record or any truncated or flipped byte is one InputError naming
// the file and the record, never a read past the end. Archives are built here the way torch.save writes them.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/tensor_archive.hpp"
#include "actseq/test/zip_writer.hpp"

namespace actseq::predictor {
namespace {

std::string int32_bytes(std::int64_t value) {
  std::string out;
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xFF));
  return out;
}
std::string unicode(const std::string& text) {
  std::string out = "X";
  out += int32_bytes(static_cast<std::int64_t>(text.size()));
  return out += text;
}
std::string int_tuple(const std::vector<std::int64_t>& values) {
  std::string out = "(";
  for (const std::int64_t v : values) {
    out += 'J';
    out += int32_bytes(v);
  }
  return out + "t";
}

// data.pkl of {"w": a float tensor on storage "0" of `numel` elements, viewed at offset / sizes / strides}, in the
// instructions torch.save uses.
std::string state_dict_pickle(std::int64_t numel, std::int64_t offset, const std::vector<std::int64_t>& sizes,
                              const std::vector<std::int64_t>& strides) {
  std::string p = "\x80\x02}(";
  p += unicode("w");
  p += "ctorch._utils\n_rebuild_tensor_v2\nq\x01((";
  p += unicode("storage");
  p += "ctorch\nFloatStorage\n";
  p += unicode("0");
  p += unicode("cpu");
  p += 'J';
  p += int32_bytes(numel);
  p += "tQJ";
  p += int32_bytes(offset);
  p += int_tuple(sizes);
  p += int_tuple(strides);
  p += "\x89"
       "ccollections\nOrderedDict\n)Rt";
  p += "R";
  p += unicode("b");
  p += "h\x01u.";  // a second entry: the memoised global recalled (BINGET)
  return p;
}

std::string archive(const std::string& pickle, std::size_t record_bytes) {
  return test::write_stored_zip({{"archive/data.pkl", pickle},
                                 {"archive/data/0", std::string(record_bytes, '\x01')},
                                 {"archive/version", "3\n"}});
}

std::string refusal(const std::string& bytes) {
  try {
    check_tensor_archive(bytes, "m/weights.pt");
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("m/weights.pt", 0), 0U) << what;
    return what;
  }
  return {};
}

TEST(TensorArchive, ATensorThatFitsItsRecordPasses) {
  EXPECT_EQ(refusal(archive(state_dict_pickle(6, 0, {2, 3}, {3, 1}), 24)), "");
  EXPECT_EQ(refusal(archive(state_dict_pickle(6, 2, {2, 2}, {2, 1}), 24)), "");  // the last element is 5
  EXPECT_EQ(refusal(archive(state_dict_pickle(0, 0, {0, 3}, {3, 1}), 0)), "");   // an empty tensor
}

TEST(TensorArchive, ArchivesThatTorchWritesPass) {
  // torch.save of a state dict, and torch.jit.save of a scripted module (the layout of checkpoint.pt and of a
  // TorchScript model: objects, constants.pkl, compressed code records).
  for (const char* name : {"state_dict.pt", "script_module.pt"}) {
    EXPECT_EQ(refusal(read_file(std::string(TEST_DATA_DIR) + "/tensor_archive/" + name)), "") << name;
  }
}

TEST(TensorArchive, ARecordShorterThanItsStorageIsRefusedNamingIt) {
  const std::string what = refusal(archive(state_dict_pickle(6, 0, {2, 3}, {3, 1}), 23));
  EXPECT_NE(what.find("record \"archive/data/0\" holds 23 bytes, its storage needs 6 elements of 4 bytes"),
            std::string::npos)
      << what;
  EXPECT_NE(refusal(archive(state_dict_pickle(-1, 0, {0}, {1}), 8)).find("archive/data/0"), std::string::npos);
}

TEST(TensorArchive, AViewPastItsStorageIsRefused) {
  EXPECT_NE(refusal(archive(state_dict_pickle(6, 1, {2, 3}, {3, 1}), 24)).find("reaches past the 6 elements"),
            std::string::npos);
  // Sizes whose element count wraps 64 bits.
  EXPECT_NE(refusal(archive(state_dict_pickle(6, 0, {0x7FFFFFFF, 0x7FFFFFFF, 0x7FFFFFFF}, {0x7FFFFFFF, 1, 1}), 24))
                .find("reaches past"),
            std::string::npos);
  EXPECT_NE(refusal(archive(state_dict_pickle(6, 0, {2, 3}, {-3, 1}), 24)).find("negative"), std::string::npos);
}

TEST(TensorArchive, AMissingStorageRecordIsRefused) {
  const std::string bytes =
      test::write_stored_zip({{"archive/data.pkl", state_dict_pickle(6, 0, {6}, {1})}, {"archive/version", "3\n"}});
  EXPECT_NE(refusal(bytes).find("storage record \"archive/data/0\" is missing"), std::string::npos);
}

TEST(TensorArchive, EveryTruncationIsRefused) {
  const std::string bytes = archive(state_dict_pickle(6, 0, {2, 3}, {3, 1}), 24);
  for (std::size_t n = 0; n < bytes.size(); ++n) EXPECT_NE(refusal(bytes.substr(0, n)), "") << n << " bytes";
}

TEST(TensorArchive, AnyFlippedByteIsRefusedOrHarmless) {
  const std::string bytes = archive(state_dict_pickle(6, 0, {2, 3}, {3, 1}), 24);
  int refused = 0;
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    for (const unsigned char value : {0x00, 0x7F, 0xFF}) {
      std::string damaged = bytes;
      damaged[at] = static_cast<char>(value);
      if (!refusal(damaged).empty()) ++refused;  // refusal() fails the test on anything but an InputError
    }
  }
  EXPECT_GT(refused, static_cast<int>(bytes.size()));  // most damage is seen, not only the sizes'
}

}  // namespace
}  // namespace actseq::predictor
