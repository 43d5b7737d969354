# Writes a C++ source holding the default template design file as a string, so `nanoservo
# identify` finds it from any directory. Inputs: TEMPLATE, OUTPUT.
get_filename_component(name "${TEMPLATE}" NAME)
file(READ "${TEMPLATE}" text)
file(WRITE "${OUTPUT}.tmp" "// Generated from ${name} by tools/identify/cmake_embed_template.cmake.\n#include \"default_template.hpp\"\n\nnamespace nanoservo::cli {\nconst char* const kDefaultTemplateName = \"${name}\";\nconst char* const kDefaultTemplateText = R\"nanoservo_toml(${text})nanoservo_toml\";\n}  // namespace nanoservo::cli\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
