// Models of FMUs hosted in one program without the fmi2* layer (freefloat_hosted_model in
// build/cmake/FreeFloatFmu.cmake): FF_FMI_HOSTED declares a model's factory, Hosted holds one
// model with its State at the table's start values, as the layer's reset leaves it, and is
// its Context (warnings to stderr). Used by bench/monolithic.cpp and the allocation tests.
#pragma once

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "freefloat/fmi/model.hpp"

/// Declares the two functions of a model built with FF_FMI_REGISTER_AS=name (registration.hpp).
#define FF_FMI_HOSTED(name)                         \
  namespace ff::fmi::registry::name {               \
  const ::ff::fmi::ModelDescription& description(); \
  std::unique_ptr<::ff::fmi::ModelBase> create();   \
  }

namespace ff::fmi {

/// One model with its State at the table's start values, as the FMI layer's reset leaves it.
class Hosted : public Context {
 public:
  Hosted(std::string name, const ModelDescription& md, std::unique_ptr<ModelBase> model)
      : name_(std::move(name)), md_(md), model_(std::move(model)) {
    // What Instance::reset() does: the State's defaults, then the declared start values.
    auto* bytes = static_cast<unsigned char*>(model_->state());
    for (const auto& v : md_.variables) {
      if (!v.hasStart) continue;
      if (v.type == Type::Real) {
        std::memcpy(bytes + v.offset, &v.start, sizeof(double));
      } else {
        const int i = static_cast<int>(v.start);
        std::memcpy(bytes + v.offset, &i, sizeof(int));
      }
    }
    model_->onReset(*this);
  }
  const std::string& instanceName() const override { return name_; }
  void warning(const std::string& message) override {
    std::fprintf(stderr, "warning: %s: %s\n", name_.c_str(), message.c_str());
  }
  void info(const std::string&) override {}

  ModelBase& model() { return *model_; }
  /// The Real variable `name` or the array name[1..N]: its first element and N.
  double* real(const std::string& name, int* n) {
    const Variable* first = nullptr;
    int count = 0;
    for (const auto& v : md_.variables) {
      if (v.type != Type::Real) continue;
      if (v.name == name || v.name == name + "[" + std::to_string(count + 1) + "]") {
        if (!first) first = &v;
        ++count;
      }
    }
    if (!first) throw std::runtime_error(name_ + " has no Real variable '" + name + "'");
    if (n) *n = count;
    return reinterpret_cast<double*>(static_cast<unsigned char*>(model_->state()) + first->offset);
  }
  void setInteger(const std::string& name, int value) {
    std::memcpy(static_cast<unsigned char*>(model_->state()) + md_.find(name).offset, &value,
                sizeof(int));
  }

 private:
  std::string name_;
  const ModelDescription& md_;
  std::unique_ptr<ModelBase> model_;
};

}  // namespace ff::fmi
