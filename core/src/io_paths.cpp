#include "actseq/core/io_paths.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq {

namespace fs = std::filesystem;

namespace {

// Absolute, symlinks of the existing part resolved, "." and ".." gone, no trailing separator.
fs::path resolved(const fs::path& path) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) out = fs::absolute(path).lexically_normal();
  if (!out.has_filename() && out.has_parent_path() && out != out.root_path()) out = out.parent_path();
  return out;
}

std::string named(const std::string& option, const fs::path& path) {
  return fmt::format("{} {}", option, quote_for_message(path.string(), 120));
}

}  // namespace

bool same_path(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  return resolved(a) == resolved(b);
}

bool is_within(const fs::path& path, const fs::path& folder) {
  const fs::path p = resolved(path);
  const fs::path f = resolved(folder);
  auto [f_end, p_end] = std::mismatch(f.begin(), f.end(), p.begin(), p.end());
  return f_end == f.end();
}

IoPaths& IoPaths::input_file(std::string option, fs::path path) {
  if (!path.empty()) inputs_.push_back({std::move(option), std::move(path), false});
  return *this;
}

IoPaths& IoPaths::input_folder(std::string option, fs::path path) {
  if (!path.empty()) inputs_.push_back({std::move(option), std::move(path), true});
  return *this;
}

IoPaths& IoPaths::output_file(std::string option, fs::path path) {
  if (!path.empty()) outputs_.push_back({std::move(option), std::move(path), false});
  return *this;
}

IoPaths& IoPaths::output_folder(std::string option, fs::path path, FolderWrite use) {
  if (!path.empty()) outputs_.push_back({std::move(option), std::move(path), true, use});
  return *this;
}

void IoPaths::check() const {
  const auto refuse = [](const std::string& what) { throw ConfigError(what); };
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Entry& out = outputs_[i];
    std::error_code ec;
    const fs::file_status status = fs::status(out.path, ec);
    if (!out.folder && fs::is_directory(status))
      refuse(fmt::format("{} is a folder; it must name a file", named(out.option, out.path)));
    if (out.folder && fs::exists(status) && !fs::is_directory(status))
      refuse(fmt::format("{} exists and is not a folder", named(out.option, out.path)));
    if (!out.folder) output_kind(out.path);  // IoError for a block device or socket, before any work

    for (const Entry& in : inputs_) {
      if (same_path(out.path, in.path))
        refuse(fmt::format("{} is the same {} as {}: an output must not replace an input", named(out.option, out.path),
                           in.folder ? "folder" : "file", named(in.option, in.path)));
      if (in.folder && is_within(out.path, in.path))
        refuse(fmt::format("{} lies inside the input folder {}: outputs must go elsewhere", named(out.option, out.path),
                           named(in.option, in.path)));
      if (out.folder && out.use == FolderWrite::replaced && is_within(in.path, out.path))
        refuse(fmt::format("{} lies inside the output folder {}, which is replaced as a whole",
                           named(in.option, in.path), named(out.option, out.path)));
    }
    for (std::size_t j = 0; j < i; ++j) {
      const Entry& other = outputs_[j];
      if (same_path(out.path, other.path))
        refuse(fmt::format("{} and {} name the same {}: each output needs its own", named(other.option, other.path),
                           named(out.option, out.path), out.folder || other.folder ? "path" : "file"));
      const auto inside_replaced = [](const Entry& a, const Entry& folder) {
        return folder.folder && folder.use == FolderWrite::replaced && is_within(a.path, folder.path);
      };
      if (inside_replaced(out, other) || inside_replaced(other, out)) {
        const Entry& folder = inside_replaced(out, other) ? other : out;
        const Entry& inner = inside_replaced(out, other) ? out : other;
        refuse(fmt::format("{} lies inside the output folder {}, which is replaced as a whole",
                           named(inner.option, inner.path), named(folder.option, folder.path)));
      }
    }
  }
}

}  // namespace actseq
