-- wrk script for benches/http/soak.sh: POST the file named by $BODY as application/json, in 30 s
-- cycles of a 10 s burst (no think time) and 20 s of light load (200 ms think time per connection).
local f = assert(io.open(os.getenv("BODY"), "rb"))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"

function delay()
  if os.time() % 30 < 10 then
    return 0
  end
  return 200
end
