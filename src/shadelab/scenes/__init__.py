"""The chapter's three demo scenes as TOML data (sphere, shadow, specular)."""
