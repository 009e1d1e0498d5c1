// FMU state snapshots (fmi2GetFMUstate/SetFMUstate) and their serialized form.
//
// Serialized layout (native byte order; the state only travels between instances of the same
// binary):
//   offset  size  field
//   0       8     magic "FFFMUST\0"
//   8       4     format version (1)
//   12      4     size of Bookkeeping
//   16      8     model State size (ModelDescription::stateSize)
//   24      40    GUID of the FMU, NUL padded
//   64      ...   Bookkeeping, then the model State bytes
#include <cstring>

#include "instance.hpp"

namespace ff::fmi {
namespace {

constexpr char kFileMagic[8] = {'F', 'F', 'F', 'M', 'U', 'S', 'T', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr std::size_t kGuidField = 40;
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + kGuidField;

bool knownState(unsigned s) {
  return s == kInstantiated || s == kInitializationMode || s == kStepComplete || s == kStepFailed ||
         s == kStepCanceled || s == kTerminated || s == kError;
}

}  // namespace

void Instance::saveState(Snapshot& out) const {
  out.magic = Snapshot::kMagic;
  out.bk = bk;
  out.state.assign(stateBytes(), stateBytes() + md_.stateSize);
}

void Instance::restoreState(const Snapshot& in) {
  if (in.magic != Snapshot::kMagic) throw Error("FMUstate is not an FMU state of this FMU");
  if (in.state.size() != md_.stateSize)
    throw Error("FMUstate holds " + std::to_string(in.state.size()) + " state bytes, model '" +
                md_.modelName + "' needs " + std::to_string(md_.stateSize));
  if (!knownState(in.bk.fmiState)) throw Error("FMUstate holds an invalid FMI state");
  std::memcpy(stateBytes(), in.state.data(), md_.stateSize);
  bk = in.bk;
  model_->onStateRestored(*this);
}

std::size_t Instance::serializedSize() const {
  return kHeader + sizeof(Bookkeeping) + md_.stateSize;
}

void Instance::serialize(const Snapshot& in, fmi2Byte* out, std::size_t size) const {
  if (in.magic != Snapshot::kMagic) throw Error("FMUstate is not an FMU state of this FMU");
  if (size != serializedSize())
    throw Error("serialized state needs " + std::to_string(serializedSize()) + " bytes, got " +
                std::to_string(size));
  const std::uint32_t bkSize = sizeof(Bookkeeping);
  const std::uint64_t stateSize = md_.stateSize;
  char guid[kGuidField] = {};
  std::memcpy(guid, guid_.data(), std::min(guid_.size(), kGuidField - 1));
  char* p = out;
  std::memcpy(p, kFileMagic, 8);
  std::memcpy(p + 8, &kFormat, 4);
  std::memcpy(p + 12, &bkSize, 4);
  std::memcpy(p + 16, &stateSize, 8);
  std::memcpy(p + 24, guid, kGuidField);
  std::memcpy(p + kHeader, &in.bk, sizeof(Bookkeeping));
  std::memcpy(p + kHeader + sizeof(Bookkeeping), in.state.data(), md_.stateSize);
}

void Instance::deserialize(const fmi2Byte* in, std::size_t size, Snapshot& out) const {
  if (size < kHeader || std::memcmp(in, kFileMagic, 8) != 0)
    throw Error("the data is not a serialized FreeFloat FMU state (bad magic or too short)");
  std::uint32_t format = 0, bkSize = 0;
  std::uint64_t stateSize = 0;
  std::memcpy(&format, in + 8, 4);
  std::memcpy(&bkSize, in + 12, 4);
  std::memcpy(&stateSize, in + 16, 8);
  const std::string guid(in + 24, strnlen(in + 24, kGuidField));
  if (format != kFormat)
    throw Error("serialized state has format " + std::to_string(format) + ", expected " +
                std::to_string(kFormat));
  if (guid != guid_)
    throw Error("serialized state belongs to the FMU with GUID " + guid + ", this one is " + guid_);
  if (bkSize != sizeof(Bookkeeping) || stateSize != md_.stateSize || size != serializedSize())
    throw Error("serialized state has the wrong size (" + std::to_string(size) + " bytes, " +
                "expected " + std::to_string(serializedSize()) + ")");
  Snapshot s;
  std::memcpy(&s.bk, in + kHeader, sizeof(Bookkeeping));
  if (!knownState(s.bk.fmiState)) throw Error("serialized state holds an invalid FMI state");
  s.state.assign(in + kHeader + sizeof(Bookkeeping), in + size);
  out = std::move(s);
}

}  // namespace ff::fmi
