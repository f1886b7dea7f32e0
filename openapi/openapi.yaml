# OpenAPI spec: lands with the HTTP service issue.
