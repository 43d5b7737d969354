#pragma once
// The template design file `nanoservo identify` uses without --template: the shipped
// tools/designs/paper-50hz.toml, built in (cmake_embed_template.cmake).
namespace nanoservo::cli {
extern const char* const kDefaultTemplateName;
extern const char* const kDefaultTemplateText;
}  // namespace nanoservo::cli
