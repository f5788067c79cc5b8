//! Scenario files (TOML): the paper's car and bump overridden field by field.
