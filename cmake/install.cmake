# install rules and package config: see issue 2 (filled by the build-infrastructure work)
