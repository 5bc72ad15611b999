# An image with the `cell` command, for deploy/k8s/ (build from the repository root:
# `docker build -f deploy/Dockerfile -t pkm-cell .`). rust-toolchain.toml pins the toolchain.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p pkm-cell --bin cell

FROM debian:bookworm-slim
COPY --from=build /src/target/release/cell /usr/local/bin/cell
COPY --from=build /src/scenarios /usr/local/share/pkm-cell/scenarios
WORKDIR /work
