# The cell stack on Debian 12, built and tested the way CI does it (same install script, same
# build and test commands). From the repository root:
#   docker build -f docker/Dockerfile -t cell-stack .
#   docker run --rm cell-stack                 # ./cell test
#   docker run --rm -it cell-stack ./cell run  # the simulated cell, headless
# Debian 12 (bookworm) with Node.js 20 (the HMI's browser tests need it; Debian 12's own is 18);
# everything else comes from Debian's archives through scripts/install_deps.sh.
FROM node:20-bookworm

ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
WORKDIR /cell
# The install script first, so that the package layer is cached across source changes.
COPY scripts/install_deps.sh scripts/install_deps.sh
RUN bash scripts/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN ./cell build
CMD ["./cell", "test"]
