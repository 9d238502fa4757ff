"""The bench scripts' REST calls: GET one resource, or every page of a list, with a bearer token."""
import json
import urllib.request


class Rest:
    def __init__(self, api, token):
        self.api, self.token = api, token

    def get(self, path):
        r = urllib.request.Request(self.api + path, headers={"Authorization": "Bearer " + self.token})
        return json.load(urllib.request.urlopen(r))

    def get_all(self, path):
        items = []
        while True:
            page = self.get(f"{path}?limit=1000&offset={len(items)}")["items"]
            items += page
            if len(page) < 1000:
                return items
