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
      # WELDPATH_API_TOKEN: "change-me" # enables bearer-token auth
      RUST_LOG: "info"
    volumes:
      - weldpath-data:/data
    # Running jobs checkpoint on SIGTERM; give them time to do so.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  weldpath-data:
