// FMU state snapshots (fmi2GetFMUstate/SetFMUstate) and their serialized form.
//
// Serialized layout (native byte order; the state only travels between instances of the same
// binary):
//   offset  size  field
//   0       8     magic "FFFMUST\0"
//   8       4     format version (2)
//   12      4     size of Bookkeeping
//   16      8     model State size (ModelDescription::stateSize)
//   24      40    modelIdentifier of the FMU, NUL padded
//   64      40    GUID of the FMU, NUL padded
//   104     ...   Bookkeeping, then the model State bytes
//   end-8   8     checksum: 64-bit FNV-1a of every byte before it
// A state whose checksum does not match was corrupted on its way (a file, a network): it is
// refused before any of its bytes reach the model.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "instance.hpp"

namespace ff::fmi {
namespace {

constexpr char kFileMagic[8] = {'F', 'F', 'F', 'M', 'U', 'S', 'T', '\0'};
constexpr std::uint32_t kFormat = 2;
constexpr std::size_t kTag = Snapshot::kTagField;
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 2 * kTag;
constexpr std::size_t kChecksum = 8;

bool knownState(unsigned s) {
  return s == kInstantiated || s == kInitializationMode || s == kStepComplete || s == kStepFailed ||
         s == kStepCanceled || s == kTerminated || s == kError || s == kEventMode ||
         s == kContinuousTimeMode;
}

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void writeTag(char (&field)[kTag], const std::string& text) {
  std::memset(field, 0, kTag);
  std::memcpy(field, text.data(), std::min(text.size(), kTag - 1));
}

std::string readTag(const char* field) { return std::string(field, strnlen(field, kTag)); }

/// A tag read from foreign bytes, fit for a log message: other bytes than printable ASCII as
/// \xNN.
std::string printable(const std::string& tag) {
  std::string out;
  for (unsigned char c : tag) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

}  // namespace

Snapshot& Instance::snapshot(void* fmuState) const {
  if (!fmuState) throw Error("FMUstate is NULL");
  auto* snap = static_cast<Snapshot*>(fmuState);
  if (snap->magic != Snapshot::kMagic)
    throw Error("FMUstate is not an FMU state made by fmi2GetFMUstate of a FreeFloat FMU");
  char model[kTag], guid[kTag];
  writeTag(model, md_.modelName);
  writeTag(guid, guid_);
  if (std::memcmp(snap->model, model, kTag) != 0 || std::memcmp(snap->guid, guid, kTag) != 0)
    throw Error("FMUstate belongs to model '" + printable(readTag(snap->model)) + "' (GUID " +
                printable(readTag(snap->guid)) + "), not to this FMU, model '" + md_.modelName +
                "' (GUID " + guid_ + ")");
  return *snap;
}

void Instance::saveState(Snapshot& out) const {
  out.magic = Snapshot::kMagic;
  writeTag(out.model, md_.modelName);
  writeTag(out.guid, guid_);
  out.bk = bk;
  out.state.assign(stateBytes(), stateBytes() + md_.stateSize);
}

void Instance::restoreState(const Snapshot& in) {
  if (in.state.size() != md_.stateSize)
    throw Error("FMUstate holds " + std::to_string(in.state.size()) + " state bytes, model '" +
                md_.modelName + "' needs " + std::to_string(md_.stateSize));
  if (!knownState(in.bk.fmiState)) throw Error("FMUstate holds an invalid FMI state");
  std::memcpy(stateBytes(), in.state.data(), md_.stateSize);
  bk = in.bk;
  model_->onStateRestored(*this);
}

std::size_t Instance::serializedSize() const {
  return kHeader + sizeof(Bookkeeping) + md_.stateSize + kChecksum;
}

void Instance::serialize(const Snapshot& in, fmi2Byte* out, std::size_t size) const {
  if (size != serializedSize())
    throw Error("serialized state needs " + std::to_string(serializedSize()) + " bytes, got " +
                std::to_string(size));
  if (in.state.size() != md_.stateSize)
    throw Error("FMUstate holds " + std::to_string(in.state.size()) + " state bytes, model '" +
                md_.modelName + "' needs " + std::to_string(md_.stateSize));
  const std::uint32_t bkSize = sizeof(Bookkeeping);
  const std::uint64_t stateSize = md_.stateSize;
  char* p = out;
  std::memcpy(p, kFileMagic, 8);
  std::memcpy(p + 8, &kFormat, 4);
  std::memcpy(p + 12, &bkSize, 4);
  std::memcpy(p + 16, &stateSize, 8);
  std::memcpy(p + 24, in.model, kTag);
  std::memcpy(p + 24 + kTag, in.guid, kTag);
  std::memcpy(p + kHeader, &in.bk, sizeof(Bookkeeping));
  std::memcpy(p + kHeader + sizeof(Bookkeeping), in.state.data(), md_.stateSize);
  const std::uint64_t sum = fnv1a(p, size - kChecksum);
  std::memcpy(p + size - kChecksum, &sum, kChecksum);
}

void Instance::deserialize(const fmi2Byte* in, std::size_t size, Snapshot& out) const {
  if (size < kHeader + kChecksum || std::memcmp(in, kFileMagic, 8) != 0)
    throw Error("the data is not a serialized FreeFloat FMU state (bad magic or too short: " +
                std::to_string(size) + " bytes)");
  std::uint32_t format = 0, bkSize = 0;
  std::uint64_t stateSize = 0;
  std::memcpy(&format, in + 8, 4);
  std::memcpy(&bkSize, in + 12, 4);
  std::memcpy(&stateSize, in + 16, 8);
  const std::string model = readTag(in + 24), guid = readTag(in + 24 + kTag);
  if (format != kFormat)
    throw Error("serialized state has format " + std::to_string(format) + ", expected " +
                std::to_string(kFormat));
  if (model != md_.modelName || guid != guid_)
    throw Error("serialized state belongs to model '" + printable(model) + "' (GUID " +
                printable(guid) + "), not to this FMU, model '" + md_.modelName + "' (GUID " +
                guid_ + ")");
  if (size != serializedSize())
    throw Error("serialized state has the wrong size (" + std::to_string(size) + " bytes, " +
                "expected " + std::to_string(serializedSize()) + "): truncated or padded");
  if (bkSize != sizeof(Bookkeeping) || stateSize != md_.stateSize)
    throw Error("serialized state declares " + std::to_string(bkSize) + " + " +
                std::to_string(stateSize) + " state bytes, model '" + md_.modelName + "' has " +
                std::to_string(sizeof(Bookkeeping)) + " + " + std::to_string(md_.stateSize));
  std::uint64_t stored = 0;
  std::memcpy(&stored, in + size - kChecksum, kChecksum);
  if (stored != fnv1a(in, size - kChecksum))
    throw Error("serialized state is corrupt: its checksum does not match its content");
  Snapshot s;
  saveState(s);  // the tag of this FMU (checked equal above) and a state of the right size
  std::memcpy(&s.bk, in + kHeader, sizeof(Bookkeeping));
  if (!knownState(s.bk.fmiState)) throw Error("serialized state holds an invalid FMI state");
  std::memcpy(s.state.data(), in + kHeader + sizeof(Bookkeeping), md_.stateSize);
  out = std::move(s);
}

}  // namespace ff::fmi
