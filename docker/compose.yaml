# docker compose -f docker/compose.yaml up --build
services:
  weldpath:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: weldpath:latest
    ports:
      - "8080:8080"
    environment:
      WELDPATH_ADDR: "0.0.0.0:8080"
      WELDPATH_DB: "/data/weldpath.db"
      # WELDPATH_WORKERS: "4"          # default: the container's available cores
      # WELDPATH_RECORDINGS_MIB: "128" # per running job: recorded runs kept by the bottleneck search
      # WELDPATH_API_TOKEN: "change-me" # enables bearer-token auth
      RUST_LOG: "info"
    volumes:
      - weldpath-data:/data
    # Running jobs checkpoint on SIGTERM; give them time to do so.
    stop_grace_period: 30s
    restart: unless-stopped

  # Scale-out profile: PostgreSQL and two stateless weldpath replicas sharing it.
  #   docker compose -f docker/compose.yaml --profile cluster up --build
  # Node A answers on :8081, node B on :8082; either serves every job.
  postgres:
    profiles: ["cluster"]
    image: postgres:16
    environment:
      POSTGRES_USER: "weldpath"
      POSTGRES_PASSWORD: "weldpath"
      POSTGRES_DB: "weldpath"
    volumes:
      - weldpath-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U weldpath -d weldpath"]
      interval: 2s
      timeout: 2s
      retries: 30
    restart: unless-stopped

  weldpath-a:
    profiles: ["cluster"]
    image: weldpath:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    depends_on:
      postgres:
        condition: service_healthy
    ports:
      - "8081:8080"
    environment: &node-env
      WELDPATH_ADDR: "0.0.0.0:8080"
      WELDPATH_DB: "postgres://weldpath:weldpath@postgres:5432/weldpath"
      WELDPATH_NODE_ID: "weldpath-a"
      WELDPATH_LEASE_TTL: "30"
      WELDPATH_LEASE_RENEW: "5"
      RUST_LOG: "info"
    stop_grace_period: 30s
    restart: unless-stopped

  weldpath-b:
    profiles: ["cluster"]
    image: weldpath:latest
    depends_on:
      postgres:
        condition: service_healthy
    ports:
      - "8082:8080"
    environment:
      <<: *node-env
      WELDPATH_NODE_ID: "weldpath-b"
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  weldpath-data:
  weldpath-pg:
