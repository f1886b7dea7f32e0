-- wrk script for benches/http/soak.sh: POST the file named by $BODY as application/json, in 30 s
-- cycles of a 10 s burst (no think time) and 20 s of light load (200 ms think time per connection).
-- After a 503 the thread's next request waits $RETRY_AFTER_MS (default 1000, the Retry-After the
-- service sends), as a well-behaved client would; 0 retries at once (a 503 storm).
local f = assert(io.open(os.getenv("BODY"), "rb"))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"

local retry_after_ms = tonumber(os.getenv("RETRY_AFTER_MS") or "1000")
local refused = false

function response(status, headers, body)
  if status == 503 then
    refused = true
  end
end

function delay()
  if refused and retry_after_ms > 0 then
    refused = false
    return retry_after_ms
  end
  if os.time() % 30 < 10 then
    return 0
  end
  return 200
end
