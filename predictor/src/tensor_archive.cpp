#include "actseq/predictor/tensor_archive.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>

#include "actseq/core/error.hpp"

namespace actseq::predictor {

namespace {

constexpr std::uint32_t kEndOfDirectorySignature = 0x06054b50;
constexpr std::uint32_t kDirectoryEntrySignature = 0x02014b50;
constexpr std::uint32_t kLocalHeaderSignature = 0x04034b50;
constexpr std::size_t kEndOfDirectorySize = 22;
constexpr std::size_t kDirectoryEntrySize = 46;
constexpr std::size_t kLocalHeaderSize = 30;

// Little-endian integers at a checked position of the archive.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, const std::string& source) : bytes_(bytes), source_(source) {}

  std::uint64_t number(std::uint64_t at, int width, std::string_view what) const {
    if (at > bytes_.size() || bytes_.size() - at < static_cast<std::uint64_t>(width)) {
      throw InputError(source_, std::nullopt, fmt::format("not a LibTorch archive: truncated in its {}", what));
    }
    std::uint64_t value = 0;
    for (int i = width - 1; i >= 0; --i) value = (value << 8U) | static_cast<unsigned char>(bytes_[at + i]);
    return value;
  }

 private:
  std::string_view bytes_;
  const std::string& source_;
};

std::optional<std::uint64_t> find_end_of_directory(std::string_view bytes, const ByteReader& read) {
  if (bytes.size() < kEndOfDirectorySize) return std::nullopt;
  // The end record sits at the end, followed by a comment of at most 65535 bytes.
  const std::uint64_t last = bytes.size() - kEndOfDirectorySize;
  const std::uint64_t first = last > 65535 ? last - 65535 : 0;
  for (std::uint64_t at = last + 1; at-- > first;) {
    if (read.number(at, 4, "end record") == kEndOfDirectorySignature &&
        at + kEndOfDirectorySize + read.number(at + 20, 2, "end record") == bytes.size()) {
      return at;
    }
  }
  return std::nullopt;
}

}  // namespace

std::vector<ZipRecord> read_zip_records(std::string_view bytes, const std::string& source, std::string_view kind) {
  const ByteReader read(bytes, source);
  const std::optional<std::uint64_t> end = find_end_of_directory(bytes, read);
  if (!end)
    throw InputError(source, std::nullopt,
                     fmt::format("not {} (truncated or damaged: no zip directory at its end)", kind));
  const std::uint64_t count = read.number(*end + 10, 2, "end record");
  const std::uint64_t directory_size = read.number(*end + 12, 4, "end record");
  const std::uint64_t directory_offset = read.number(*end + 16, 4, "end record");
  if (count == 0xFFFF || directory_size == 0xFFFFFFFF || directory_offset == 0xFFFFFFFF) {
    throw InputError(source, std::nullopt, "a zip64 archive (over 4 GiB or 65535 records): not a model file");
  }
  if (directory_offset > *end || *end - directory_offset < directory_size) {
    throw InputError(source, std::nullopt, "not a LibTorch archive: its zip directory lies outside the file");
  }
  std::vector<ZipRecord> records;
  std::set<std::string> names;
  std::uint64_t at = directory_offset;
  for (std::uint64_t i = 0; i < count; ++i) {
    if (at + kDirectoryEntrySize > directory_offset + directory_size ||
        read.number(at, 4, "zip directory") != kDirectoryEntrySignature) {
      throw InputError(source, std::nullopt,
                       fmt::format("not a LibTorch archive: zip directory entry {} of {} is damaged", i + 1, count));
    }
    const std::uint64_t flags = read.number(at + 8, 2, "zip directory");
    const std::uint64_t method = read.number(at + 10, 2, "zip directory");
    ZipRecord record;
    record.stored_size = read.number(at + 20, 4, "zip directory");
    record.size = read.number(at + 24, 4, "zip directory");
    const std::uint64_t name_size = read.number(at + 28, 2, "zip directory");
    const std::uint64_t extra_size = read.number(at + 30, 2, "zip directory");
    const std::uint64_t comment_size = read.number(at + 32, 2, "zip directory");
    const std::uint64_t local_offset = read.number(at + 42, 4, "zip directory");
    const std::uint64_t entry_end = at + kDirectoryEntrySize + name_size + extra_size + comment_size;
    if (entry_end > directory_offset + directory_size) {
      throw InputError(source, std::nullopt,
                       fmt::format("not a LibTorch archive: zip directory entry {} of {} is damaged", i + 1, count));
    }
    record.name = std::string(bytes.substr(at + kDirectoryEntrySize, name_size));
    const std::string where = fmt::format("record \"{}\"", record.name);
    if (!names.insert(record.name).second) {
      throw InputError(source, std::nullopt, fmt::format("two records named \"{}\": the file is damaged", record.name));
    }
    if ((flags & 1U) != 0) throw InputError(source, std::nullopt, where + " is encrypted: not a model file");
    if (record.stored_size == 0xFFFFFFFF || record.size == 0xFFFFFFFF || local_offset == 0xFFFFFFFF) {
      throw InputError(source, std::nullopt, where + " is a zip64 record (over 4 GiB): not a model file");
    }
    if (method != 0 && method != 8) {
      throw InputError(source, std::nullopt,
                       fmt::format("{} uses zip method {}, not stored or deflated", where, method));
    }
    record.deflated = method == 8;
    if (!record.deflated && record.stored_size != record.size) {
      throw InputError(source, std::nullopt,
                       fmt::format("{} is stored with {} bytes but says it holds {}: the file is damaged", where,
                                   record.stored_size, record.size));
    }
    if (read.number(local_offset, 4, where) != kLocalHeaderSignature) {
      throw InputError(source, std::nullopt, where + " has no local header where the directory says: damaged");
    }
    record.data_offset = local_offset + kLocalHeaderSize + read.number(local_offset + 26, 2, where) +
                         read.number(local_offset + 28, 2, where);
    if (record.data_offset > directory_offset || directory_offset - record.data_offset < record.stored_size) {
      throw InputError(source, std::nullopt,
                       fmt::format("{} is {} bytes but the file ends before them (truncated or damaged)", where,
                                   record.stored_size));
    }
    records.push_back(std::move(record));
    at = entry_end;
  }
  return records;
}

namespace {

// What the pickle walk keeps of a value: enough to recognise storages and the tensors rebuilt on them.
struct PickleValue {
  enum class Kind { other, integer, string, global, tuple, storage };
  Kind kind = Kind::other;
  std::int64_t integer = 0;                               // an integer, or a storage's element count
  bool big_integer = false;                               // LONG1 wider than 64 bits
  std::string text;                                       // a string, a global's "module.name", a storage's record name
  std::vector<std::shared_ptr<const PickleValue>> items;  // a tuple's
  int depth = 0;                                          // nesting, bounded so no walk recurses far
};
using Value = std::shared_ptr<const PickleValue>;

constexpr int kMaxNesting = 100;

// Bytes per element of the storage classes LibTorch pickles (torch.<Type>Storage).
std::optional<std::uint64_t> element_size(const std::string& storage_class) {
  static const std::map<std::string, std::uint64_t> sizes = {
      {"torch.FloatStorage", 4},    {"torch.DoubleStorage", 8},       {"torch.HalfStorage", 2},
      {"torch.BFloat16Storage", 2}, {"torch.LongStorage", 8},         {"torch.IntStorage", 4},
      {"torch.ShortStorage", 2},    {"torch.CharStorage", 1},         {"torch.ByteStorage", 1},
      {"torch.BoolStorage", 1},     {"torch.ComplexFloatStorage", 8}, {"torch.ComplexDoubleStorage", 16},
      {"torch.QInt8Storage", 1},    {"torch.QUInt8Storage", 1},       {"torch.QInt32Storage", 4},
      {"torch.QUInt4x2Storage", 1}, {"torch.QUInt2x4Storage", 1},     {"torch.ComplexHalfStorage", 4}};
  auto it = sizes.find(storage_class);
  if (it == sizes.end()) return std::nullopt;
  return it->second;
}

// Walks one pickle (`<root>/<name>.pkl`) as LibTorch's unpickler would, checking every storage and tensor.
class PickleWalk {
 public:
  PickleWalk(std::string_view pickle, std::string pickle_name, std::string storage_prefix,
             const std::map<std::string, const ZipRecord*>& records, const std::string& source)
      : pickle_(pickle),
        pickle_name_(std::move(pickle_name)),
        storage_prefix_(std::move(storage_prefix)),
        records_(records),
        source_(source) {}

  void run() {
    while (true) {
      const std::uint64_t opcode_at = at_;
      const auto opcode = static_cast<unsigned char>(take(1)[0]);
      if (opcode == '.') return;  // STOP
      step(opcode, opcode_at);
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(source_, std::nullopt, fmt::format("record \"{}\": {}", pickle_name_, what));
  }

  std::string_view take(std::uint64_t n) {
    if (pickle_.size() - at_ < n) fail("the pickle ends in the middle of an instruction (truncated or damaged)");
    const std::string_view piece = pickle_.substr(at_, n);
    at_ += n;
    return piece;
  }
  std::uint64_t take_number(int width) {
    const std::string_view piece = take(static_cast<std::uint64_t>(width));
    std::uint64_t value = 0;
    for (int i = width - 1; i >= 0; --i) value = (value << 8U) | static_cast<unsigned char>(piece[i]);
    return value;
  }
  std::string take_line() {
    const std::size_t end = pickle_.find('\n', at_);
    if (end == std::string_view::npos) fail("the pickle ends inside a global name (truncated or damaged)");
    std::string line(pickle_.substr(at_, end - at_));
    at_ = end + 1;
    return line;
  }

  Value pop() {
    if (stack_.size() <= base()) fail("the pickle takes a value it never pushed (damaged)");
    Value value = std::move(stack_.back());
    stack_.pop_back();
    return value;
  }
  std::size_t base() const { return marks_.empty() ? 0 : marks_.back(); }
  std::vector<Value> pop_to_mark() {
    if (marks_.empty()) fail("the pickle closes a group it never opened (damaged)");
    std::vector<Value> items(std::make_move_iterator(stack_.begin() + static_cast<std::ptrdiff_t>(marks_.back())),
                             std::make_move_iterator(stack_.end()));
    stack_.resize(marks_.back());
    marks_.pop_back();
    return items;
  }
  void push(PickleValue value) { stack_.push_back(std::make_shared<const PickleValue>(std::move(value))); }
  void push_integer(std::int64_t n) {
    PickleValue v;
    v.kind = PickleValue::Kind::integer;
    v.integer = n;
    push(std::move(v));
  }
  void push_string(std::string_view text, PickleValue::Kind kind = PickleValue::Kind::string) {
    PickleValue v;
    v.kind = kind;
    v.text = std::string(text);
    push(std::move(v));
  }
  void push_tuple(std::vector<Value> items) {
    PickleValue v;
    v.kind = PickleValue::Kind::tuple;
    for (const Value& item : items) v.depth = std::max(v.depth, item->depth + 1);
    if (v.depth > kMaxNesting) fail(fmt::format("tuples nested over {} deep: not a tensor archive", kMaxNesting));
    v.items = std::move(items);
    push(std::move(v));
  }
  void push_other() { push(PickleValue{}); }
  void memoize(std::uint64_t index) {
    if (stack_.empty()) fail("the pickle remembers a value it never pushed (damaged)");
    memo_[index] = stack_.back();
  }
  void recall(std::uint64_t index) {
    auto it = memo_.find(index);
    if (it == memo_.end()) fail(fmt::format("the pickle recalls value {} it never stored (damaged)", index));
    stack_.push_back(it->second);
  }

  // One instruction, by its opcode (Python's pickletools names them).
  void step(unsigned char opcode, std::uint64_t opcode_at) {
    switch (opcode) {
      case 0x80:  // PROTO
        take(1);
        return;
      case 0x95:  // FRAME: a length hint
        take(8);
        return;
      case '(':  // MARK
        marks_.push_back(stack_.size());
        return;
      case 'q':  // BINPUT
        memoize(take_number(1));
        return;
      case 'r':  // LONG_BINPUT
        memoize(take_number(4));
        return;
      case 0x94:  // MEMOIZE
        memoize(memo_.size());
        return;
      case 'h':  // BINGET
        recall(take_number(1));
        return;
      case 'j':  // LONG_BINGET
        recall(take_number(4));
        return;
      case 'N':   // NONE
      case 0x88:  // NEWTRUE
      case 0x89:  // NEWFALSE
      case ']':   // EMPTY_LIST
      case '}':   // EMPTY_DICT
        push_other();
        return;
      case 'K':  // BININT1
        push_integer(static_cast<std::int64_t>(take_number(1)));
        return;
      case 'M':  // BININT2
        push_integer(static_cast<std::int64_t>(take_number(2)));
        return;
      case 'J':  // BININT, signed
        push_integer(static_cast<std::int32_t>(take_number(4)));
        return;
      case 0x8a:  // LONG1
        long1();
        return;
      case 'G':  // BINFLOAT
        take(8);
        push_other();
        return;
      case 'X':  // BINUNICODE
      case 'T':  // BINSTRING
        push_string(take(take_number(4)));
        return;
      case 0x8d:  // BINUNICODE8
        push_string(take(take_number(8)));
        return;
      case 0x8c:  // SHORT_BINUNICODE
      case 'U':   // SHORT_BINSTRING
        push_string(take(take_number(1)));
        return;
      case 'B':  // BINBYTES
        take(take_number(4));
        push_other();
        return;
      case 'C':  // SHORT_BINBYTES
        take(take_number(1));
        push_other();
        return;
      case ')':  // EMPTY_TUPLE
        push_tuple({});
        return;
      case 't':  // TUPLE
        push_tuple(pop_to_mark());
        return;
      case 0x85:  // TUPLE1
      case 0x86:  // TUPLE2
      case 0x87:  // TUPLE3
        tuple_of(opcode - 0x84);
        return;
      case 'l':  // LIST
      case 'd':  // DICT
        pop_to_mark();
        push_other();
        return;
      case 'a':  // APPEND
      case 'b':  // BUILD
        pop();
        return;
      case 'e':  // APPENDS
      case 'u':  // SETITEMS
        pop_to_mark();
        return;
      case 's':  // SETITEM
        pop();
        pop();
        return;
      case 'c':  // GLOBAL
        global();
        return;
      case 0x93:  // STACK_GLOBAL
        stack_global();
        return;
      case 0x81:  // NEWOBJ
        pop();
        pop();
        push_other();
        return;
      case 'R':  // REDUCE
        reduce();
        return;
      case 'Q':  // BINPERSID
        persistent_storage();
        return;
      default:
        fail(fmt::format("unknown pickle instruction 0x{:02x} at byte {}: not a LibTorch archive", opcode, opcode_at));
    }
  }

  void long1() {
    const std::uint64_t n = take_number(1);
    const std::string_view digits = take(n);
    PickleValue v;
    v.kind = PickleValue::Kind::integer;
    if (n > 8) {
      v.big_integer = true;
    } else if (n > 0) {
      std::uint64_t value = 0;
      for (std::uint64_t i = n; i-- > 0;) value = (value << 8U) | static_cast<unsigned char>(digits[i]);
      if (n < 8 && (static_cast<unsigned char>(digits[n - 1]) & 0x80U) != 0) value |= ~std::uint64_t{0} << (8 * n);
      v.integer = static_cast<std::int64_t>(value);
    }
    push(std::move(v));
  }
  void tuple_of(int n) {
    std::vector<Value> items(static_cast<std::size_t>(n));
    for (int i = n - 1; i >= 0; --i) items[static_cast<std::size_t>(i)] = pop();
    push_tuple(std::move(items));
  }
  void global() {
    std::string module = take_line();
    push_string(module + "." + take_line(), PickleValue::Kind::global);
  }
  void stack_global() {
    const Value name = pop();
    const Value module = pop();
    if (name->kind != PickleValue::Kind::string || module->kind != PickleValue::Kind::string) {
      fail("a global named by something other than two strings (damaged)");
    }
    push_string(module->text + "." + name->text, PickleValue::Kind::global);
  }

  static bool is_integer(const Value& v) { return v->kind == PickleValue::Kind::integer && !v->big_integer; }

  // ('storage', torch.<Type>Storage, key, location, numel): the record <prefix><key> must hold numel elements.
  void persistent_storage() {
    const Value id = pop();
    const auto& f = id->items;
    if (id->kind != PickleValue::Kind::tuple || f.size() != 5 || f[0]->kind != PickleValue::Kind::string ||
        f[0]->text != "storage" || f[1]->kind != PickleValue::Kind::global || f[2]->kind != PickleValue::Kind::string ||
        !is_integer(f[4])) {
      fail("a persistent reference that is not a tensor storage (damaged or not a LibTorch archive)");
    }
    const std::optional<std::uint64_t> item_bytes = element_size(f[1]->text);
    if (!item_bytes) fail(fmt::format("unknown storage type \"{}\"", f[1]->text));
    const std::string record_name = storage_prefix_ + f[2]->text;
    auto it = records_.find(record_name);
    if (it == records_.end()) fail(fmt::format("a tensor's storage record \"{}\" is missing", record_name));
    const std::int64_t numel = f[4]->integer;
    const std::uint64_t have = it->second->size;
    if (numel < 0 || static_cast<std::uint64_t>(numel) > have / *item_bytes) {
      throw InputError(source_, std::nullopt,
                       fmt::format("record \"{}\" holds {} bytes, its storage needs {} elements of {} bytes: the "
                                   "file is damaged (truncated tensor)",
                                   record_name, have, numel, *item_bytes));
    }
    PickleValue v;
    v.kind = PickleValue::Kind::storage;
    v.integer = numel;
    v.text = record_name;
    push(std::move(v));
  }

  void reduce() {
    const Value args = pop();
    const Value callable = pop();
    if (callable->kind == PickleValue::Kind::global &&
        (callable->text == "torch._utils._rebuild_tensor_v2" || callable->text == "torch._utils._rebuild_tensor")) {
      check_tensor_view(*args);
    }
    push_other();
  }

  // _rebuild_tensor_v2(storage, storage_offset, size, stride, ...): the view must lie inside the storage.
  void check_tensor_view(const PickleValue& args) {
    const auto& a = args.items;
    if (args.kind != PickleValue::Kind::tuple || a.size() < 4 || a[0]->kind != PickleValue::Kind::storage ||
        !is_integer(a[1]) || a[2]->kind != PickleValue::Kind::tuple || a[3]->kind != PickleValue::Kind::tuple ||
        a[2]->items.size() != a[3]->items.size()) {
      fail("a tensor whose storage, offset, sizes or strides are malformed (damaged)");
    }
    const std::string& storage = a[0]->text;
    const std::int64_t offset = a[1]->integer;
    if (offset < 0) fail(fmt::format("a tensor on \"{}\" starts at a negative offset", storage));
    const auto numel = static_cast<std::uint64_t>(a[0]->integer);
    // The last element the view reaches, checked at every step so no stated size can wrap it around.
    auto last = static_cast<std::uint64_t>(offset);
    bool empty = false;
    bool wraps = false;
    for (std::size_t d = 0; d < a[2]->items.size(); ++d) {
      const Value& size = a[2]->items[d];
      const Value& stride = a[3]->items[d];
      if (!is_integer(size) || !is_integer(stride) || size->integer < 0 || stride->integer < 0) {
        fail(fmt::format("a tensor on \"{}\" has a negative or malformed size or stride", storage));
      }
      if (size->integer == 0) {
        empty = true;
        continue;
      }
      const auto span = static_cast<std::uint64_t>(size->integer - 1);
      const auto step = static_cast<std::uint64_t>(stride->integer);
      if (step != 0 && span > (UINT64_MAX - last) / step) {
        wraps = true;
      } else {
        last += span * step;
      }
    }
    if (!empty && (wraps || last >= numel)) {
      throw InputError(source_, std::nullopt,
                       fmt::format("a tensor on record \"{}\" reaches past the {} elements of its storage: the file "
                                   "is damaged",
                                   storage, numel));
    }
  }

  std::string_view pickle_;
  std::string pickle_name_;
  std::string storage_prefix_;
  const std::map<std::string, const ZipRecord*>& records_;
  const std::string& source_;
  std::uint64_t at_ = 0;
  std::vector<Value> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint64_t, Value> memo_;
};

}  // namespace

void check_tensor_archive(std::string_view bytes, const std::string& source, std::string_view kind) {
  const std::vector<ZipRecord> records = read_zip_records(bytes, source, kind);
  if (records.empty()) throw InputError(source, std::nullopt, fmt::format("not {} (an empty zip)", kind));
  // LibTorch takes the first record's top folder as the archive's root and ignores records outside it.
  const std::string root = records.front().name.substr(0, records.front().name.find('/')) + "/";
  std::map<std::string, const ZipRecord*> by_name;
  for (const ZipRecord& record : records) by_name[record.name] = &record;
  bool has_pickle = false;
  for (const ZipRecord& record : records) {
    const std::string& name = record.name;
    if (name.rfind(root, 0) != 0 || name.size() <= root.size() + 4 || name.compare(name.size() - 4, 4, ".pkl") != 0 ||
        name.find('/', root.size()) != std::string::npos) {
      continue;
    }
    has_pickle = true;
    if (record.deflated) {
      throw InputError(source, std::nullopt,
                       fmt::format("record \"{}\" is compressed: not a file LibTorch or actseq writes", name));
    }
    // data.pkl's storages are the records data/<key>, constants.pkl's constants/<key>.
    const std::string prefix = name.substr(0, name.size() - 4) + "/";
    PickleWalk(bytes.substr(record.data_offset, record.size), name, prefix, by_name, source).run();
  }
  if (!has_pickle) throw InputError(source, std::nullopt, fmt::format("not {} (no pickle record inside)", kind));
}

}  // namespace actseq::predictor
