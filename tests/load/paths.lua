-- wrk script: GET each path given after "--" in turn, on every connection.
local paths = {}
local n = 0
function init(args)
  for i, p in ipairs(args) do paths[i] = p end
end
function request()
  n = n + 1
  return wrk.format("GET", paths[(n % #paths) + 1])
end
